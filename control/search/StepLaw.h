#pragma once
// The step law of the coordinate search (control/search/CoordinateSearch.h), a value in the
// manner of ViSP's vpAdaptiveGain: how long the next trial of joint j is, how that length
// reacts to an improving or a worsening trial of j, and which stopping rule goes with it.
//
//   delta_j = clamp(m_j * lambda(theta) * theta, floor, ceiling)                       (deg)
//   lambda(theta) = (gainNear - gainFar) exp(-gainSlope theta / (gainNear - gainFar)) + gainFar
//
// theta is the misalignment the heuristic shows at the best point (so the step is large far
// from the goal and small near it); m_j grows (x growFactor, up to 4) after an improving
// trial of j and shrinks (x shrinkFactor, down to 1e-3) after a worsening one; the very
// first trial of each joint is capped at firstDeg. floor = floorDeg, raised to the reading's
// noise as an angle when noiseFloor is set (a smaller move cannot be judged against the
// noise); ceiling = max(ceilingDeg, floor). floorDeg and ceilingDeg are scaled by 1/2 at each
// refinement and by phaseScale when a new phase resumes the search.
//
// The constant step is the special case floorDeg == ceilingDeg == delta: the clamp leaves
// delta whatever theta and m_j are (the article's fixed increment). Each law carries the
// stopping rule that suits it:
//   noJointImproves (the article's): the search ends when both directions of both joints
//     failed from the present best and neither joint has seen the best move since; with
//     refinements left the steps are halved and the search resumes instead;
//   atTolerance: the search ends when theta <= max(tolerance, floorDeg, 2 noise) or when
//     both joints keep failing (twice in a row at the floor, or eight times in a row);
//   onePass (the constant law's rule in a resumed phase, Hybrid's fine phase): one trial of
//     each joint, toward the side the previous phase's failed trials showed lower, kept if it
//     improves; 2 rotations, 3 when the last trial fails and the robot returns (Table I's
//     "+2", "+3").
// Either way the search commands a return to the best point before it reports done.
#include <string>

namespace vrcm {

// The strategy "fixed": the article's search with a constant step law.
struct FixedParameters {
    // Table I's proportional growth (17, 35, 66 steps at 15.6, 28.7, 51.4 deg) is matched by
    // this increment; see docs/controller.md.
    double incrementDeg = 1.5;    // [0.01, 20]
    int halvings = 0;             // [0, 30] halve the increment this many times after convergence
};

// The strategy "adaptive": the same search with the adaptive law below (gainNear, gainFar,
// gainSlope are vpAdaptiveGain's lambda(0), lambda(infinity) and -lambda'(0)).
struct AdaptiveParameters {
    double initialDeg = 20.0;     // [0.01, 90] cap on the very first increment of each joint
    double growFactor = 1.5;      // [1, 10] multiplier m_j after an improving move
    double shrinkFactor = 0.5;    // [0.05, 0.99] multiplier m_j after a worsening move
    double maxDeg = 30.0;         // [0.01, 90] cap on one increment
    double minDeg = 0.005;        // [1e-9, 10] smallest increment; converged below this angle
    double gainNear = 0.8;        // [0.01, 2] lambda at theta = 0
    double gainFar = 0.5;         // [0.01, 2] lambda far from the goal (<= gainNear)
    double gainSlope = 0.05;      // [0, 10] d lambda / d theta at 0 (per degree)
};

class StepLaw {
public:
  enum class Stop { NoJointImproves, AtTolerance, OnePass };

  struct Spec {
      double floorDeg = 1.0;
      double ceilingDeg = 1.0;
      double firstDeg = 1e300;  // cap on the first trial of each joint
      bool noiseFloor = false;
      double gainNear = 1.0;   // lambda(0)
      double gainFar = 1.0;    // lambda(infinity), <= gainNear
      double gainSlope = 0.0;  // -d lambda / d theta at 0 (per degree)
      double growFactor = 1.0;
      double shrinkFactor = 1.0;
      int refinements = 0;          // halvings when no joint improves (noJointImproves)
      double phaseScale = 1.0;      // step scale when a new phase resumes the search
      bool keepDirections = false;  // a new phase resumes with the directions that last worked
      Stop stop = Stop::NoJointImproves;
      Stop phaseStop = Stop::NoJointImproves;  // the rule of a resumed phase (resumeFrom)
    };

    // The article's fixed increment delta (deg), halved `halvings` times after convergence;
    // a new phase (Hybrid's fine phase) resumes at half the step for one pass (onePass).
    static StepLaw constant(double incrementDeg, int halvings);
    // The article's suggested "large initial step, adapted as the solution is approached";
    // a new phase keeps the directions.
    static StepLaw adaptive(const AdaptiveParameters& p);

    explicit StepLaw(const Spec& spec);
    const Spec& spec() const { return spec_; }
    // The stopping rule in force: the law's own, or its phaseStop once resumeFrom() was called.
    Stop stop() const { return resumed_ ? spec_.phaseStop : spec_.stop; }
    bool keepsDirections() const { return spec_.keepDirections; }

    double gain(double thetaDeg) const;
    double multiplier(int joint) const { return m_[joint]; }
    // The floor of a step at this reading noise (deg), and the floor without noise.
    double floorDeg(double noiseDeg) const;
    double minimumDeg() const { return spec_.floorDeg * scale_; }
    // The length of the next trial of `joint` at misalignment theta with reading noise (deg).
    double incrementDeg(int joint, double thetaDeg, double noiseDeg) const;

    void restart();  // the search starts: multipliers 1, full step, own rule
    void resumeFrom(const StepLaw& before);  // a new phase resumes what `before` reached
    void improved(int joint);
    void worsened(int joint);
    bool refine();                           // halve the steps if a refinement is left
    void stopRefining() { refinementsLeft_ = 0; }

private:
    Spec spec_;
    double scale_ = 1.0;
    int refinementsLeft_ = 0;
    double m_[2] = {1.0, 1.0};
    bool first_[2] = {true, true};
    bool resumed_ = false;
};

}  // namespace vrcm
