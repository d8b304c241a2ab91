// The plots' axis ticks (app/cli/Plot.h).
#include <gtest/gtest.h>

#include <cmath>

#include "app/cli/Plot.h"

using namespace vrcm::cli;

TEST(PlotTicks, OneTwoOrFiveTimesAPowerOfTenAcrossTheRange) {
    const std::vector<double> t = axisTicks(0.0, 1.0, 8);
    ASSERT_EQ(t.size(), 11u);
    for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], 0.1 * double(i), 1e-12);
    const std::vector<double> u = axisTicks(-3.2, 7.9, 6);
    ASSERT_FALSE(u.empty());
    EXPECT_DOUBLE_EQ(u.front(), -2.0);
    EXPECT_DOUBLE_EQ(u.back(), 6.0);
}

// Runs with a noise-free tracker can end with the same error to the last digits: the range is
// then below the values' resolution, and stepping through it once never ended (vrcm
// montecarlo died with std::bad_alloc drawing its histograms).
TEST(PlotTicks, ARangeBelowTheValuesResolutionGivesOneTick) {
    const double v = 0.72306503899419972;
    const std::vector<double> t = axisTicks(v, std::nextafter(v, 1.0), 8);
    ASSERT_EQ(t.size(), 1u);
    EXPECT_EQ(t.front(), v);
    EXPECT_LE(axisTicks(v, v + 1e-13, 8).size(), 90u);
    // Where a whole step is about the values' resolution (k += 1 would stop advancing).
    const double big = std::ldexp(1.0, 53);
    EXPECT_LE(axisTicks(big, big + 4.0, 8).size(), 90u);
    EXPECT_LE(axisTicks(3.0 * big, 3.0 * big + 64.0, 8).size(), 90u);
}
