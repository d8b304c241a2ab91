#pragma once
// Shared by the volume reader tests: a generated oblique test volume with bright spheres at
// known LPS positions, temporary folders, and matching detected spheres to the truth.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <string>
#include <unistd.h>
#include <vector>

#include "control/image/FiducialDetection.h"
#include "control/image/Volume.h"

namespace vrcm::test {

struct TempDir {
    std::filesystem::path path;
    explicit TempDir(const std::string& tag) {
        path = std::filesystem::temp_directory_path() /
               ("vrcm-images-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
        std::filesystem::remove_all(path);
        std::filesystem::create_directories(path);
    }
    ~TempDir() {
        std::error_code ec;
        std::filesystem::remove_all(path, ec);
    }
    std::string file(const std::string& name) const { return (path / name).string(); }
    static int& counter() {
        static int c = 0;
        return c;
    }
};

// The spheres' centres (LPS, mm) inside testVolume().
inline std::vector<Vector3d> testSpheresLps() { return {{-40, 35, -62}, {-22, 48, -70}, {-31, 30, -50}, {-15, 42, -58}}; }

// 64x56x40 voxels of 1.1 x 0.9 x 1.7 mm (in-plane anisotropic, so a swapped spacing shows),
// turned 20 degrees about (0.3, 1, 0.5): an oblique, right-handed grid. Values are integers
// (exact in every stored type): 40 background, spheres of radius 3 mm at 2400 with partial
// volume by 3^3 supersampling, and integer noise.
inline Volume testVolume() {
    Volume v;
    v.size = {64, 56, 40};
    v.spacingMm = Vector3d(1.1, 0.9, 1.7);
    v.directionLps = rotationFromAxisAngleDeg(Vector3d(0.3, 1, 0.5), 20);
    v.originLps = Vector3d(-60, 10, -90);
    v.voxels.assign(v.voxelCount(), 0.0f);
    const std::vector<Vector3d> spheres = testSpheresLps();
    std::mt19937_64 rng(99);
    std::uniform_int_distribution<int> noise(-6, 6);
    for (int k = 0; k < v.size[2]; ++k)
        for (int j = 0; j < v.size[1]; ++j)
            for (int i = 0; i < v.size[0]; ++i) {
                double frac = 0;
                const Vector3d c = v.ijkToLps(Vector3d(i, j, k));
                for (const Vector3d& s : spheres) {
                    if ((c - s).norm() > 5.0) continue;
                    for (int a = 0; a < 3; ++a)
                        for (int b = 0; b < 3; ++b)
                            for (int e = 0; e < 3; ++e)
                                if ((v.ijkToLps(Vector3d(i + (a - 1) / 3.0, j + (b - 1) / 3.0, k + (e - 1) / 3.0)) - s)
                                        .norm() < 3.0)
                                    frac += 1.0 / 27;
                }
                v.voxels[v.index(i, j, k)] = static_cast<float>(std::round(40 + 2360 * frac) + noise(rng));
            }
    return v;
}

inline void expectSameGeometry(const Volume& a, const Volume& b, double tolMm) {
    EXPECT_EQ(a.size, b.size);
    EXPECT_LT((a.spacingMm - b.spacingMm).cwiseAbs().maxCoeff(), tolMm) << a.spacingMm.transpose();
    EXPECT_LT((a.originLps - b.originLps).cwiseAbs().maxCoeff(), tolMm) << a.originLps.transpose();
    EXPECT_LT((a.directionLps - b.directionLps).cwiseAbs().maxCoeff(), tolMm) << a.directionLps;
}

// Every sphere found within tolMm of its true LPS position.
inline void expectSpheresFound(const Volume& v, const std::vector<Vector3d>& truthLps, double tolMm) {
    const Result<FiducialDetection> d = detectSphericalFiducials(v);
    ASSERT_TRUE(d.ok()) << d.message();
    const std::vector<FiducialCandidate> a = d->accepted();
    ASSERT_EQ(a.size(), truthLps.size());
    for (const Vector3d& t : truthLps) {
        double best = 1e9;
        for (const FiducialCandidate& c : a) best = std::min(best, (c.lps - t).norm());
        EXPECT_LT(best, tolMm) << "sphere at LPS " << t.transpose();
    }
}

}  // namespace vrcm::test
