// The Volume's geometry (voxel index to LPS and RAS, oblique grids) and the spherical fiducial
// detector on synthetic volumes with known sphere centres.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/image/FiducialDetection.h"
#include "control/image/Volume.h"

using namespace vrcm;

namespace {

// An oblique, anisotropic grid.
Volume obliqueGrid() {
    Volume v;
    v.size = {90, 80, 60};
    v.spacingMm = Vector3d(0.9, 0.8, 1.3);
    v.directionLps = rotationFromAxisAngleDeg(Vector3d(0.2, 1, 0.4), 25);
    v.originLps = Vector3d(-40, 30, -35);
    v.voxels.assign(v.voxelCount(), 0.0f);
    return v;
}

// Bright spheres (partial volume by 4^3 supersampling) in a noisy background on that grid.
Volume sphereVolume(const std::vector<Vector3d>& centresLps, double radius, unsigned seed) {
    Volume v = obliqueGrid();
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> noise(0, 10);
    for (int k = 0; k < v.size[2]; ++k)
        for (int j = 0; j < v.size[1]; ++j)
            for (int i = 0; i < v.size[0]; ++i) {
                double inside = 0;
                const Vector3d c = v.ijkToLps(Vector3d(i, j, k));
                bool near = false;
                for (const Vector3d& s : centresLps) near = near || (c - s).norm() < radius + 2.0;
                if (near) {
                    for (int a = 0; a < 4; ++a)
                        for (int b = 0; b < 4; ++b)
                            for (int e = 0; e < 4; ++e) {
                                const Vector3d p =
                                    v.ijkToLps(Vector3d(i + (a + 0.5) / 4 - 0.5, j + (b + 0.5) / 4 - 0.5, k + (e + 0.5) / 4 - 0.5));
                                for (const Vector3d& s : centresLps)
                                    if ((p - s).norm() < radius) inside += 1.0 / 64;
                            }
                }
                v.voxels[v.index(i, j, k)] = static_cast<float>(40 + 2400 * inside + noise(rng));
            }
    return v;
}

}  // namespace

TEST(Volume, IndexToPatientCoordinatesAndBack) {
    Volume v;
    v.size = {4, 5, 6};
    v.voxels.assign(v.voxelCount(), 0.0f);
    v.spacingMm = Vector3d(0.5, 0.7, 2.0);
    v.directionLps = rotationFromAxisAngleDeg(Vector3d(1, 1, 0), 30);
    v.originLps = Vector3d(10, -20, 30);
    ASSERT_TRUE(v.validate().ok());
    const Vector3d ijk(1.5, 2, 3.25);
    const Vector3d lps = v.originLps + v.directionLps * Vector3d(0.75, 1.4, 6.5);
    EXPECT_LT((v.ijkToLps(ijk) - lps).norm(), 1e-12);
    EXPECT_LT((v.ijkToRas(ijk) - Vector3d(-lps.x(), -lps.y(), lps.z())).norm(), 1e-12);
    EXPECT_LT((v.lpsToIjk(lps) - ijk).norm(), 1e-12);
    EXPECT_LT((v.rasToIjk(lpsToRas(lps)) - ijk).norm(), 1e-12);
    const Eigen::Vector4d h = v.ijkToRas() * Eigen::Vector4d(ijk.x(), ijk.y(), ijk.z(), 1);
    EXPECT_LT((h.head<3>() - lpsToRas(lps)).norm(), 1e-12);
    EXPECT_NEAR(v.obliquityDeg(), 30.0, 1e-9);
    v.directionLps = Matrix3d::Identity();
    EXPECT_NEAR(v.obliquityDeg(), 0.0, 1e-12);
    EXPECT_EQ(v.index(3, 4, 5), v.voxelCount() - 1);
}

TEST(Volume, ValidateRefusesBrokenGeometry) {
    Volume v;
    v.size = {2, 2, 2};
    v.voxels.assign(8, 0.0f);
    EXPECT_TRUE(v.validate().ok());
    v.directionLps(0, 1) = 0.3;  // sheared
    EXPECT_FALSE(v.validate().ok());
    v.directionLps = Matrix3d::Identity();
    v.directionLps(2, 2) = -1;  // left-handed is fine
    EXPECT_TRUE(v.validate().ok());
    v.spacingMm.y() = 0;
    EXPECT_FALSE(v.validate().ok());
    v.spacingMm.y() = 1;
    v.voxels.pop_back();
    EXPECT_FALSE(v.validate().ok());
}

TEST(FiducialDetection, FindsSpheresAtTheirTrueCentresOnAnObliqueGrid) {
    // Centres between voxels, inside the grid, in LPS.
    const Volume g = obliqueGrid();
    const std::vector<Vector3d> centres = {g.ijkToLps(Vector3d(30.3, 30.6, 20.2)), g.ijkToLps(Vector3d(55.5, 40.1, 25.7)),
                                           g.ijkToLps(Vector3d(40.8, 55.4, 35.5)), g.ijkToLps(Vector3d(65.2, 25.9, 40.1))};
    const Volume v = sphereVolume(centres, 2.5, 21);
    const Result<FiducialDetection> d = detectSphericalFiducials(v);
    ASSERT_TRUE(d.ok()) << d.message();
    const std::vector<FiducialCandidate> a = d->accepted();
    ASSERT_EQ(a.size(), centres.size());
    for (const Vector3d& c : centres) {
        double best = 1e9;
        const FiducialCandidate* match = nullptr;
        for (const FiducialCandidate& f : a)
            if ((f.lps - c).norm() < best) {
                best = (f.lps - c).norm();
                match = &f;
            }
        EXPECT_LT(best, 0.2) << "sphere at " << c.transpose();
        EXPECT_NEAR(match->diameterMm, 5.0, 0.8);
        EXPECT_GT(match->roundness, 0.8);
        EXPECT_LT((match->ras - lpsToRas(match->lps)).norm(), 1e-12);
    }
}

TEST(FiducialDetection, RejectsWhatIsNotAMarkerAndSaysWhy) {
    Volume v;
    v.size = {60, 60, 40};
    v.voxels.assign(v.voxelCount(), 0.0f);
    // A rod (not round), a single hot voxel (too small), a slab at the edge (cut), a big ball.
    for (int i = 10; i < 40; ++i) v.voxels[v.index(i, 10, 10)] = v.voxels[v.index(i, 11, 10)] = 3000;
    v.voxels[v.index(30, 30, 20)] = 3000;
    for (int j = 0; j < 60; ++j)
        for (int k = 0; k < 5; ++k) v.voxels[v.index(0, j, k)] = 3000;
    for (int k = 0; k < 40; ++k)
        for (int j = 0; j < 60; ++j)
            for (int i = 0; i < 60; ++i)
                if ((Vector3d(i, j, k) - Vector3d(40, 42, 22)).norm() < 8) v.voxels[v.index(i, j, k)] = 3000;
    const Result<FiducialDetection> d = detectSphericalFiducials(v);
    ASSERT_TRUE(d.ok());
    EXPECT_TRUE(d->accepted().empty());
    ASSERT_EQ(d->candidates.size(), 4u);
    std::string reasons;
    for (const FiducialCandidate& c : d->candidates) reasons += c.reason + "|";
    EXPECT_NE(reasons.find("not round"), std::string::npos) << reasons;
    EXPECT_NE(reasons.find("too small"), std::string::npos) << reasons;
    EXPECT_NE(reasons.find("edge"), std::string::npos) << reasons;
    EXPECT_NE(reasons.find("too large"), std::string::npos) << reasons;
}

TEST(FiducialDetection, RefusesAThresholdThatFindsEverything) {
    // Isolated bright voxels every third voxel (26-connectivity keeps them apart): noise above
    // a threshold set too low.
    Volume v;
    v.size = {40, 40, 40};
    v.voxels.assign(v.voxelCount(), 0.0f);
    FiducialDetectionOptions o;
    o.maxComponents = 50;
    for (int k = 0; k < 40; k += 3)
        for (int j = 0; j < 40; j += 3)
            for (int i = 0; i < 40; i += 3) v.voxels[v.index(i, j, k)] = 2000;
    const Result<FiducialDetection> d = detectSphericalFiducials(v, o);
    ASSERT_FALSE(d.ok());
    EXPECT_NE(d.message().find("threshold is too low"), std::string::npos) << d.message();
}
