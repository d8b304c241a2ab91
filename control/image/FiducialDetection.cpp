#include "control/image/FiducialDetection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#include <Eigen/Eigenvalues>

#include "control/core/Text.h"

namespace vrcm {

std::vector<FiducialCandidate> FiducialDetection::accepted() const {
    std::vector<FiducialCandidate> a;
    for (const FiducialCandidate& c : candidates)
        if (c.accepted) a.push_back(c);
    return a;
}

Result<FiducialDetection> detectSphericalFiducials(const Volume& v, const FiducialDetectionOptions& o) {
    if (const Status s = v.validate(); !s) return s.error();
    if (!(o.minDiameterMm >= 0.0) || !(o.maxDiameterMm > o.minDiameterMm))
        return Error{ErrorKind::BadInput, "fiducial detection: the diameter range is empty"};
    if (!std::isfinite(o.threshold)) return Error{ErrorKind::BadInput, "fiducial detection: the threshold is not finite"};

    const int nx = v.size[0], ny = v.size[1], nz = v.size[2];
    const double voxelMm3 = v.spacingMm.prod();
    const auto thr = static_cast<float>(o.threshold);
    std::vector<std::uint8_t> seen(v.voxelCount(), 0);
    std::vector<std::size_t> stack, members;
    FiducialDetection out;

    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const std::size_t seed = v.index(i, j, k);
                if (seen[seed] || !(v.voxels[seed] > thr)) continue;
                if (static_cast<int>(out.candidates.size()) >= o.maxComponents)
                    return Error{ErrorKind::BadInput,
                                 format("fiducial detection: more than %d bright components above %s: the threshold "
                                        "is too low for this image",
                                        o.maxComponents, shortest(o.threshold).c_str())};
                // Flood fill, 26-connected.
                members.clear();
                stack.assign(1, seed);
                seen[seed] = 1;
                bool touchesEdge = false;
                while (!stack.empty()) {
                    const std::size_t at = stack.back();
                    stack.pop_back();
                    members.push_back(at);
                    const int ci = static_cast<int>(at % static_cast<std::size_t>(nx));
                    const int cj = static_cast<int>((at / static_cast<std::size_t>(nx)) % static_cast<std::size_t>(ny));
                    const int ck = static_cast<int>(at / (static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny)));
                    if (ci == 0 || cj == 0 || ck == 0 || ci == nx - 1 || cj == ny - 1 || ck == nz - 1) touchesEdge = true;
                    for (int dk = -1; dk <= 1; ++dk)
                        for (int dj = -1; dj <= 1; ++dj)
                            for (int di = -1; di <= 1; ++di) {
                                const int a = ci + di, b = cj + dj, c = ck + dk;
                                if (!v.contains(a, b, c)) continue;
                                const std::size_t q = v.index(a, b, c);
                                if (seen[q] || !(v.voxels[q] > thr)) continue;
                                seen[q] = 1;
                                stack.push_back(q);
                            }
                }

                FiducialCandidate cand;
                cand.voxelCount = static_cast<int>(members.size());
                cand.peak = -std::numeric_limits<double>::infinity();
                double wsum = 0.0;
                Vector3d wijk = Vector3d::Zero(), meanMm = Vector3d::Zero();
                std::vector<Vector3d> mm;
                mm.reserve(members.size());
                for (const std::size_t at : members) {
                    const Vector3d ijk(static_cast<double>(at % static_cast<std::size_t>(nx)),
                                       static_cast<double>((at / static_cast<std::size_t>(nx)) % static_cast<std::size_t>(ny)),
                                       static_cast<double>(at / (static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny))));
                    const double value = v.voxels[at];
                    const double w = value - o.threshold;
                    cand.peak = std::max(cand.peak, value);
                    wsum += w;
                    wijk += w * ijk;
                    mm.push_back(v.spacingMm.cwiseProduct(ijk));  // grid-aligned mm: shape only
                    meanMm += mm.back();
                }
                cand.ijk = wijk / wsum;
                cand.lps = v.ijkToLps(cand.ijk);
                cand.ras = lpsToRas(cand.lps);
                cand.diameterMm = std::cbrt(6.0 * cand.voxelCount * voxelMm3 / kPi);
                meanMm /= static_cast<double>(mm.size());
                Matrix3d cov = Matrix3d::Zero();
                for (const Vector3d& p : mm) cov += (p - meanMm) * (p - meanMm).transpose();
                cov /= static_cast<double>(mm.size());
                // A voxel is a cube, not a point: add its own spread (s^2 / 12 per axis) so a
                // blob of one or a few voxels is judged by its physical extent.
                cov += (v.spacingMm.cwiseAbs2() / 12.0).asDiagonal();
                const Vector3d ev = Eigen::SelfAdjointEigenSolver<Matrix3d>(cov).eigenvalues();
                cand.roundness = ev[2] > 0 ? std::sqrt(std::max(0.0, ev[0]) / ev[2]) : 0.0;

                if (touchesEdge)
                    cand.reason = "cut by the edge of the volume";
                else if (cand.diameterMm < o.minDiameterMm)
                    cand.reason = format("too small (%.1f mm across, at least %.1f mm expected)", cand.diameterMm,
                                         o.minDiameterMm);
                else if (cand.diameterMm > o.maxDiameterMm)
                    cand.reason = format("too large (%.1f mm across, at most %.1f mm expected)", cand.diameterMm,
                                         o.maxDiameterMm);
                else if (cand.roundness < o.minRoundness)
                    cand.reason = format("not round (roundness %.2f, at least %.2f expected)", cand.roundness,
                                         o.minRoundness);
                cand.accepted = cand.reason.empty();
                out.candidates.push_back(cand);
            }
    return out;
}

}  // namespace vrcm
