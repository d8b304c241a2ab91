// The phantom: its placement maps the suggested plan onto every built-in scenario's entry and
// target, its CT values are what it says, the fiducial detector finds its fiducials at their
// true positions (axial and oblique grids), a seed gives the same volume, and the simulated
// touches have the stated error.
#include <gtest/gtest.h>

#include <cmath>

#include "control/image/FiducialDetection.h"
#include "control/registration/PointRegistration.h"
#include "devices/files/ScenarioFile.h"
#include "devices/phantom/Phantom.h"

using namespace vrcm;

namespace {

double meanIn(const Volume& v, const Vector3d& ras, double radiusMm) {
    const Vector3d c = v.rasToIjk(ras);
    double sum = 0;
    int n = 0;
    for (int k = static_cast<int>(c.z()) - 8; k <= static_cast<int>(c.z()) + 8; ++k)
        for (int j = static_cast<int>(c.y()) - 12; j <= static_cast<int>(c.y()) + 12; ++j)
            for (int i = static_cast<int>(c.x()) - 12; i <= static_cast<int>(c.x()) + 12; ++i)
                if (v.contains(i, j, k) && (v.ijkToRas(Vector3d(i, j, k)) - ras).norm() < radiusMm) {
                    sum += v.at(i, j, k);
                    ++n;
                }
    return n ? sum / n : std::nan("");
}

void expectFiducialsFound(const PhantomDesign& d, const Volume& v, double tolMm) {
    const Result<FiducialDetection> found = detectSphericalFiducials(v);
    ASSERT_TRUE(found.ok()) << found.message();
    const std::vector<FiducialCandidate> a = found->accepted();
    ASSERT_EQ(a.size(), d.fiducials.size());
    for (const PhantomFiducial& f : d.fiducials) {
        double best = 1e9;
        for (const FiducialCandidate& c : a) best = std::min(best, (c.ras - f.ras).norm());
        EXPECT_LT(best, tolMm) << f.label;
    }
}

}  // namespace

TEST(Phantom, PlanMapsOntoEveryBuiltInScenario) {
    for (const std::string& name : builtinScenarioNames()) {
        const Scenario s = loadScenario(name);
        const Result<PhantomDesign> d = designPhantom(s);
        ASSERT_TRUE(d.ok()) << name << ": " << d.message();
        EXPECT_LT((d->imageToTracker * d->entryRas - s.plan.entryMm).norm(), 1e-9) << name;
        EXPECT_LT((d->imageToTracker * d->targetRas - s.plan.targetMm).norm(), 1e-9) << name;
        EXPECT_LT((d->imageToTracker.linear().transpose() * d->imageToTracker.linear() - Matrix3d::Identity())
                      .cwiseAbs()
                      .maxCoeff(),
                  1e-12);
        EXPECT_NEAR(d->imageToTracker.linear().determinant(), 1.0, 1e-12);
        // The entry lies on the anterior face; the lesion inside the box, below the fat layer.
        const Vector3d local = d->entryRas - d->boxCentreRas;
        EXPECT_NEAR(local.y(), d->boxSizeMm.y() / 2, 1e-9);
        const Vector3d lesion = d->lesionCentreRas - d->boxCentreRas;
        for (int a = 0; a < 3; ++a)
            EXPECT_LT(std::abs(lesion[a]) + d->lesionRadiusMm, d->boxSizeMm[a] / 2 - d->skinMm - d->fatMm) << name;
        // Fiducials: on the skin surface, not coplanar.
        ASSERT_GE(d->fiducials.size(), 6u);
        ASSERT_LE(d->fiducials.size(), 8u);
        std::vector<Vector3d> pts;
        for (const PhantomFiducial& f : d->fiducials) {
            const Vector3d r = (f.ras - d->boxCentreRas).cwiseAbs();
            EXPECT_NEAR((d->boxSizeMm / 2 - r).minCoeff(), 0.0, 1e-9) << f.label;
            pts.push_back(f.ras);
        }
        EXPECT_GT(analyseConfiguration(pts).spreadMm[2], 10.0);
    }
}

TEST(Phantom, HounsfieldValuesAndFiducialsOnAnAxialGrid) {
    const Scenario s = loadScenario("default");
    const Result<PhantomDesign> d = designPhantom(s);
    ASSERT_TRUE(d.ok());
    const Volume v = renderPhantom(*d);
    ASSERT_TRUE(v.validate().ok());
    EXPECT_NEAR(v.obliquityDeg(), 0.0, 1e-12);
    EXPECT_NEAR(meanIn(v, d->lesionCentreRas, 5.0), d->hu.lesion, 3.0);
    EXPECT_NEAR(meanIn(v, d->lesionCentreRas + Vector3d(0, 20, 0), 5.0), d->hu.tissue, 3.0);
    EXPECT_NEAR(meanIn(v, d->entryRas + Vector3d(0, 8, 0), 4.0), d->hu.air, 3.0);
    EXPECT_NEAR(meanIn(v, d->fiducials[0].ras, 1.0), d->hu.fiducial, 150.0);
    expectFiducialsFound(*d, v, 0.3);
}

TEST(Phantom, FiducialsFoundOnAnObliqueAnisotropicGrid) {
    PhantomOptions o;
    o.obliqueDeg = 25;
    o.spacingMm = Vector3d(0.9, 1.1, 1.6);
    o.seed = 4;
    const Result<PhantomDesign> d = designPhantom(loadScenario("table1-set2"), o);
    ASSERT_TRUE(d.ok()) << d.message();
    EXPECT_NEAR(d->grid.obliquityDeg(), 25.0, 8.0);
    EXPECT_GT(d->grid.obliquityDeg(), 10.0);
    const Volume v = renderPhantom(*d);
    expectFiducialsFound(*d, v, 0.35);
    EXPECT_NEAR(meanIn(v, d->lesionCentreRas, 5.0), d->hu.lesion, 3.0);
}

TEST(Phantom, DeterministicForASeed) {
    const Scenario s = loadScenario("default");
    PhantomOptions o;
    o.spacingMm = Vector3d(2, 2, 3);
    const Volume a = renderPhantom(*designPhantom(s, o)), b = renderPhantom(*designPhantom(s, o));
    EXPECT_EQ(a.voxels, b.voxels);
    o.seed = 2;
    const Volume c = renderPhantom(*designPhantom(s, o));
    EXPECT_NE(a.voxels, c.voxels);
}

TEST(Phantom, TouchesHaveTheStatedError) {
    const Result<PhantomDesign> d = designPhantom(loadScenario("default"));
    const std::vector<Vector3d> exact = touchFiducials(*d, 0.0, 1);
    for (std::size_t i = 0; i < exact.size(); ++i)
        EXPECT_LT((exact[i] - d->imageToTracker * d->fiducials[i].ras).norm(), 1e-12);
    double sq = 0;
    int n = 0;
    for (unsigned long long seed = 1; seed <= 400; ++seed) {
        const std::vector<Vector3d> t = touchFiducials(*d, 0.5, seed);
        for (std::size_t i = 0; i < t.size(); ++i, ++n) sq += (t[i] - exact[i]).squaredNorm();
    }
    EXPECT_NEAR(std::sqrt(sq / n), 0.5, 0.02);
}

TEST(Phantom, RefusesWhatItCannotBuild) {
    Scenario s = loadScenario("default");
    s.plan.targetMm = s.plan.entryMm + Vector3d(0, 0, -10);
    Result<PhantomDesign> d = designPhantom(s);
    ASSERT_FALSE(d.ok());
    EXPECT_NE(d.message().find("10.0 mm from the entry"), std::string::npos) << d.message();
    s.plan.targetMm = s.plan.entryMm + Vector3d(0, 0, -500);
    EXPECT_FALSE(designPhantom(s).ok());
    PhantomOptions o;
    o.spacingMm.x() = 0.05;
    d = designPhantom(loadScenario("default"), o);
    ASSERT_FALSE(d.ok());
    EXPECT_NE(d.message().find("spacing"), std::string::npos);
    o = PhantomOptions{};
    o.obliqueDeg = 75;
    EXPECT_FALSE(designPhantom(loadScenario("default"), o).ok());
}
