#include "control/sensing/SampleScatter.h"

#include <algorithm>
#include <cmath>

namespace vrcm {

void SampleScatter::add(int samples, double positionStdErrMm, double rotationStdErrDeg) {
    if (samples < 2 || !std::isfinite(positionStdErrMm) || !std::isfinite(rotationStdErrDeg) ||
        positionStdErrMm < 0.0 || rotationStdErrDeg < 0.0)
        return;
    const double n = samples, dof = 3.0 * (n - 1.0);
    position_ += dof * n * positionStdErrMm * positionStdErrMm;
    rotation_ += dof * n * rotationStdErrDeg * rotationStdErrDeg;
    dof_ += dof;
}

double SampleScatter::positionSigmaMm() const {
    return dof_ > 0.0 ? std::sqrt(position_ / dof_) : 0.0;
}

double SampleScatter::rotationSigmaDeg() const {
    return dof_ > 0.0 ? std::sqrt(rotation_ / dof_) : 0.0;
}

double SampleScatter::upper(double sum) const {
    return dof_ > 0.0 ? sum / dof_ * (1.0 + 2.0 * std::sqrt(2.0 / dof_)) : 0.0;
}

double SampleScatter::floorOf(double sum, int samples) const {
    return std::sqrt(upper(sum) / std::max(1, samples));
}

int SampleScatter::samplesFor(double positionTargetMm, double rotationTargetDeg, int cap) const {
    const int top = std::max(1, cap);
    if (!(dof_ > 0.0)) return 1;
    double n = 1.0;
    if (positionTargetMm > 0.0)
        n = std::max(n, position_ / dof_ / (positionTargetMm * positionTargetMm));
    if (rotationTargetDeg > 0.0)
        n = std::max(n, rotation_ / dof_ / (rotationTargetDeg * rotationTargetDeg));
    return n >= top ? top : std::max(1, static_cast<int>(std::ceil(n)));
}

}  // namespace vrcm
