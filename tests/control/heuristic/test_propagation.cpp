// First-order error propagation: the analytic gradients against central differences, the
// first-order sigma against Monte Carlo in the linear regime, and the cross product's
// blindness to translation noise.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "control/heuristic/ErrorPropagation.h"

using namespace vrcm;

namespace {

const HeuristicFunction kAll[] = {HeuristicFunction::CrossRaw, HeuristicFunction::CrossNormalised,
                                  HeuristicFunction::TipToEntry, HeuristicFunction::LineToTarget};

struct Geometry6 {
    Plan plan;
    ControllerKnowledge k;
    Pose sensor = Pose::Identity();
};

Geometry6 randomSetup(std::mt19937_64& rng) {
    std::uniform_real_distribution<double> u(-1, 1);
    Geometry6 s;
    s.plan.entryMm = Vector3d(u(rng), u(rng), u(rng)) * 20;
    s.plan.targetMm = s.plan.entryMm + Vector3d(u(rng) * 30, u(rng) * 30, -70);
    s.k.tipInSensorMm = Vector3d(u(rng), u(rng), u(rng)) * 50;
    s.k.baseInSensorMm = s.k.tipInSensorMm + Vector3d(u(rng) * 20, u(rng) * 20, 100);
    s.sensor = makePose(rotationFromAxisAngleDeg(Vector3d(u(rng), u(rng), u(rng)), 180 * u(rng)),
                        Vector3d(u(rng), u(rng), u(rng)) * 100);
    return s;
}

}  // namespace

TEST(Propagation, AnalyticGradientsMatchCentralDifferences) {
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 20; ++trial) {
        const Geometry6 s = randomSetup(rng);
        const NeedleMeasurement n = measureNeedle(s.sensor, s.k);
        for (HeuristicFunction f : kAll) {
            const Gradient6 g = gradientTipBase(f, n, s.plan);
            const double h = 1e-5;
            for (int i = 0; i < 6; ++i) {
                NeedleMeasurement a = n, b = n;
                (i < 3 ? a.tipMm : a.baseMm)(i % 3) += h;
                (i < 3 ? b.tipMm : b.baseMm)(i % 3) -= h;
                const double fd = (heuristicFunction(f, a, s.plan) - heuristicFunction(f, b, s.plan)) / (2 * h);
                // Central differences are exact to O(h^2 f''') ~ 1e-10 relative here.
                EXPECT_NEAR(g(i), fd, 1e-6 * (1.0 + std::abs(fd))) << toString(f) << " i=" << i;
            }
        }
    }
}

TEST(Propagation, PoseGradientMatchesPerturbedPoses) {
    std::mt19937_64 rng(12);
    for (int trial = 0; trial < 10; ++trial) {
        const Geometry6 s = randomSetup(rng);
        for (HeuristicFunction f : kAll) {
            const Gradient6 g = gradientPose(f, s.sensor, s.k, s.plan);
            const double h = 1e-6;
            for (int i = 0; i < 6; ++i) {
                Pose a = s.sensor, b = s.sensor;
                if (i < 3) {
                    a.translation()(i) += h;
                    b.translation()(i) -= h;
                } else {
                    a.linear() = Eigen::AngleAxisd(h, Vector3d::Unit(i - 3)).toRotationMatrix() * s.sensor.linear();
                    b.linear() = Eigen::AngleAxisd(-h, Vector3d::Unit(i - 3)).toRotationMatrix() * s.sensor.linear();
                }
                const double fd = (heuristicFunction(f, measureNeedle(a, s.k), s.plan) -
                                   heuristicFunction(f, measureNeedle(b, s.k), s.plan)) / (2 * h);
                EXPECT_NEAR(g(i), fd, 1e-4 * (1.0 + std::abs(fd))) << toString(f) << " i=" << i;
            }
        }
    }
}

TEST(Propagation, CrossProductIsBlindToTranslationNoise) {
    std::mt19937_64 rng(13);
    const Geometry6 s = randomSetup(rng);
    for (HeuristicFunction f : {HeuristicFunction::CrossRaw, HeuristicFunction::CrossNormalised}) {
        const Gradient6 g = gradientPose(f, s.sensor, s.k, s.plan);
        EXPECT_LT(g.segment<3>(0).norm(), 1e-12 * (1.0 + g.norm()));
        EXPECT_NEAR(sigmaPoseModel(f, s.sensor, s.k, s.plan, 5.0, 0.0), 0.0, 1e-9);
    }
    // The distance metric is not.
    EXPECT_GT(sigmaPoseModel(HeuristicFunction::LineToTarget, s.sensor, s.k, s.plan, 1.0, 0.0), 0.1);
}

TEST(Propagation, FirstOrderAgreesWithMonteCarloInTheLinearRegime) {
    // Small noise (linear regime) away from the minima: the Monte Carlo standard deviation of
    // N = 20000 samples has a relative standard error of 1/sqrt(2(N-1)) = 0.5%; nonlinearity
    // at this noise level is below 1%. A 4% band is several standard errors wide.
    std::mt19937_64 rng(14);
    for (int trial = 0; trial < 5; ++trial) {
        const Geometry6 s = randomSetup(rng);
        for (HeuristicFunction f : kAll) {
            const PropagationReport r = propagate(f, s.sensor, s.k, s.plan, 0.05, 0.02, 20000, 100 + trial);
            ASSERT_GT(r.sigmaFirstOrder, 0.0) << toString(f);
            EXPECT_NEAR(r.sigmaMonteCarlo / r.sigmaFirstOrder, 1.0, 0.04) << toString(f);
        }
    }
}

TEST(Propagation, IndependentCoordinatesFormSumsSquaredPartials) {
    std::mt19937_64 rng(15);
    const Geometry6 s = randomSetup(rng);
    const NeedleMeasurement n = measureNeedle(s.sensor, s.k);
    for (HeuristicFunction f : kAll) {
        const Gradient6 g = gradientTipBase(f, n, s.plan);
        double sum = 0;
        for (int i = 0; i < 6; ++i) sum += g(i) * g(i) * 0.3 * 0.3;
        EXPECT_NEAR(sigmaIndependentCoordinates(f, n, s.plan, 0.3), std::sqrt(sum), 1e-12);
    }
}
