// The planner's logic without a display: a QCoreApplication (no GUI, no X) runs the queued
// calls that bring the worker's results back, as the window's event loop does.
#include <gtest/gtest.h>

#include <QCoreApplication>

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    ::testing::InitGoogleTest(&argc, argv);
    return RUN_ALL_TESTS();
}
