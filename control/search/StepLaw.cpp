#include "control/search/StepLaw.h"

#include <algorithm>
#include <cmath>

namespace vrcm {

namespace {
constexpr double kMaxMultiplier = 4.0;
constexpr double kMinMultiplier = 1e-3;
}  // namespace

StepLaw StepLaw::constant(double incrementDeg, int halvings) {
    Spec s;
    s.floorDeg = s.ceilingDeg = incrementDeg;
    s.refinements = halvings;
    // Hybrid's fine phase resumes the same search at half the increment from where the
    // coarse phase ended and takes one trial per joint (the article's fine phase: a few small
    // Virtual RCM steps, "+2" or "+3" rotations in Table I). The coarse phase ended with both
    // directions of both joints failed at delta, so the optimum lies within about delta/2 of
    // the best point, on the side of the lower failed trial: one trial of delta/2 there leaves
    // at most delta/4 per joint, what a full search at delta/2 would leave.
    s.phaseScale = 0.5;
    s.keepDirections = false;
    s.stop = Stop::NoJointImproves;
    s.phaseStop = Stop::OnePass;
    return StepLaw(s);
}

StepLaw StepLaw::adaptive(const AdaptiveParameters& p) {
    Spec s;
    s.floorDeg = p.minDeg;
    s.ceilingDeg = p.maxDeg;
    s.firstDeg = p.initialDeg;
    s.noiseFloor = true;
    s.gainNear = p.gainNear;
    s.gainFar = p.gainFar;
    s.gainSlope = p.gainSlope;
    s.growFactor = p.growFactor;
    s.shrinkFactor = p.shrinkFactor;
    s.refinements = 0;
    s.phaseScale = 1.0;
    // Directions that improved last are likely still right.
    s.keepDirections = true;
    s.stop = Stop::AtTolerance;
    s.phaseStop = Stop::AtTolerance;
    return StepLaw(s);
}

StepLaw::StepLaw(const Spec& spec) : spec_(spec) { restart(); }

double StepLaw::gain(double theta) const {
    const double span = spec_.gainNear - spec_.gainFar;
    if (std::abs(span) < 1e-12) return spec_.gainNear;
    return span * std::exp(-spec_.gainSlope * theta / span) + spec_.gainFar;
}

double StepLaw::floorDeg(double noiseDeg) const {
    return spec_.noiseFloor ? std::max(minimumDeg(), noiseDeg) : minimumDeg();
}

double StepLaw::incrementDeg(int j, double theta, double noiseDeg) const {
    const double lo = floorDeg(noiseDeg);
    const double hi = std::max(spec_.ceilingDeg * scale_, lo);
    if (!(hi > lo)) return lo;  // the floor meets the ceiling: a constant step
    double d = m_[j] * gain(theta) * theta;
    if (first_[j]) d = std::min(d, spec_.firstDeg);
    return std::clamp(d, lo, hi);
}

void StepLaw::restart() {
    scale_ = 1.0;
    refinementsLeft_ = spec_.refinements;
    m_[0] = m_[1] = 1.0;
    first_[0] = first_[1] = true;
    resumed_ = false;
}

void StepLaw::resumeFrom(const StepLaw& before) {
    restart();
    scale_ = before.scale_ * spec_.phaseScale;
    refinementsLeft_ = before.refinementsLeft_;
    first_[0] = first_[1] = false;
    resumed_ = true;
}

void StepLaw::improved(int j) {
    m_[j] = std::min(m_[j] * spec_.growFactor, kMaxMultiplier);
    first_[j] = false;
}

void StepLaw::worsened(int j) {
    m_[j] = std::max(m_[j] * spec_.shrinkFactor, kMinMultiplier);
    first_[j] = false;
}

bool StepLaw::refine() {
    if (refinementsLeft_ <= 0) return false;
    --refinementsLeft_;
    scale_ *= 0.5;
    return true;
}

}  // namespace vrcm
