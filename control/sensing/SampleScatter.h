#pragma once
// The tracker's per-sample scatter pooled over a run's readings, and the standard errors a
// reading is not trusted below (docs/controller.md, "Noise-aware sensing").
//
// A reading of n samples estimates its standard error from its own scatter, with 3 (n - 1)
// degrees of freedom (three components): a reading of 3 samples reads it below half the truth
// about one time in 25, and one of 5 samples below 60 % of it one time in 40. The margins near
// the patient are a few such standard errors (control/search/SearchSafety.h), so a reading
// that happens to read low leaves too little of it where the tip's true error is as large as
// ever. Every reading of one tracker shows the same jitter, so the run's readings together
// know it far better: the per-sample variance n SE^2, pooled with its degrees of freedom,
//     v = sum 3 (n_i - 1) n_i SE_i^2 / N,   N = sum 3 (n_i - 1),
// and its upper confidence bound v (1 + 2 sqrt(2 / N)) (the variance of a chi-square
// estimate is 2 v^2 / N). A reading of n samples is then trusted to no less than
// sqrt(that / n) (its own standard error where that is larger: the jitter may grow with the
// pose). With correlated (AR(1)) jitter a longer reading shows a larger n SE^2 than a shorter
// one, so the floor of the shorter readings errs high (the safe side).
//
// Plain value type: the position (3-D, mm) and the rotation (RMS angle, deg) apart.
namespace vrcm {

class SampleScatter {
  public:
    // A reading of `samples` samples and its own standard errors (ignored below 2 samples or
    // when not finite).
    void add(int samples, double positionStdErrMm, double rotationStdErrDeg);
    // The least standard errors a reading of `samples` samples is trusted to: 0 before any
    // reading of 2 or more samples was added.
    double positionStdErrMm(int samples) const { return floorOf(position_, samples); }
    double rotationStdErrDeg(int samples) const { return floorOf(rotation_, samples); }
    // The fewest samples at which the pooled per-sample variance itself (not its upper bound:
    // the reading's own standard error still has to reach the targets too) meets both targets,
    // v / target^2: a reading that stops earlier stops on its own standard error reading low,
    // and early stopping picks exactly those. 1 before any reading, at most `cap`; a target
    // <= 0 asks nothing.
    int samplesFor(double positionTargetMm, double rotationTargetDeg, int cap) const;
    // The pooled per-sample standard deviations (3-D, RMS angle), 0 before any reading.
    double positionSigmaMm() const;
    double rotationSigmaDeg() const;

  private:
    double upper(double sum) const;  // the upper confidence bound of the per-sample variance
    double floorOf(double sum, int samples) const;
    double position_ = 0.0;  // sum 3 (n - 1) n SE^2
    double rotation_ = 0.0;
    double dof_ = 0.0;  // N
};

}  // namespace vrcm
