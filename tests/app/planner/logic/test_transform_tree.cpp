// The Data section's transform hierarchy (issue 16, "Slicer habits"): what is listed under what,
// and when; the live sensor pose only from an OK reading; the matrices as the panel shows them.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "app/planner/logic/TransformTree.h"

using namespace vrcm;

namespace {
const TransformNode* find(const std::vector<TransformNode>& nodes, const std::string& name) {
    for (const TransformNode& n : nodes)
        if (n.name == name) return &n;
    return nullptr;
}
}  // namespace

TEST(TransformTree, TrackerRootAndWhatIsKnown) {
    TransformInputs in;
    std::vector<TransformNode> t = transformTree(in);
    ASSERT_EQ(t.size(), 2u);
    EXPECT_EQ(t[0].name, "Tracker");
    EXPECT_EQ(t[0].parent, "");
    ASSERT_NE(find(t, "NeedleToTracker"), nullptr);
    EXPECT_FALSE(find(t, "NeedleToTracker")->matrix);
    EXPECT_EQ(find(t, "NeedleToTracker")->status, "no tracker connected");
    EXPECT_EQ(find(t, "ImageToTracker"), nullptr) << "no registration has arrived";

    Pose pose = Pose::Identity();
    pose.linear() = Eigen::AngleAxisd(0.3, Vector3d(0, 0, 1)).toRotationMatrix();
    pose.translation() = Vector3d(10, -20, 30);
    TrackerSample s;
    s.status = ToolStatus::Ok;
    s.sensorToTracker = pose;
    s.acquiredAtS = 1.5;
    CalibrationStore cal;
    cal.tip = Vector3d(1, 2, 150);
    cal.stage = StageCalibration{};
    cal.stage->matrix(0, 1) = 0.1;
    SlicerRegistrationItem reg;
    reg.imageToTracker.translation() = Vector3d(5, 6, 7);
    reg.source = "TRANSFORM 'ImageToTracker'";
    in.trackerConnected = true;
    in.sensor = s;
    in.calibration = &cal;
    in.registration = reg;
    t = transformTree(in);
    const TransformNode* n = find(t, "NeedleToTracker");
    ASSERT_NE(n, nullptr);
    ASSERT_TRUE(n->matrix);
    EXPECT_TRUE(n->matrix->isApprox(pose.matrix()));
    EXPECT_EQ(n->status, "live: OK, device time 1.50 s");
    const TransformNode* tip = find(t, "NeedleTipToNeedle");
    ASSERT_NE(tip, nullptr);
    EXPECT_EQ(tip->parent, "NeedleToTracker");
    EXPECT_EQ(Vector3d(tip->matrix->col(3).head<3>()), Vector3d(1, 2, 150));
    const TransformNode* stage = find(t, "StageToTracker");
    ASSERT_NE(stage, nullptr);
    EXPECT_EQ(stage->parent, "Tracker");
    EXPECT_EQ((*stage->matrix)(0, 1), 0.1);
    const TransformNode* image = find(t, "ImageToTracker");
    ASSERT_NE(image, nullptr);
    EXPECT_EQ(Vector3d(image->matrix->col(3).head<3>()), Vector3d(5, 6, 7));

    // A reading that is not OK has no pose to show.
    s.status = ToolStatus::OutOfView;
    in.sensor = s;
    t = transformTree(in);
    n = find(t, "NeedleToTracker");
    ASSERT_NE(n, nullptr);
    EXPECT_FALSE(n->matrix);
    EXPECT_NE(n->status.find(toString(ToolStatus::OutOfView)), std::string::npos) << n->status;
}

TEST(TransformTree, MatrixTextIsAlignedRows) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m(0, 3) = -12.3456;
    m(1, 0) = -0.00001;  // no "-0.000"
    EXPECT_EQ(matrixText(m),
              "1.000  0.000  0.000  -12.346\n"
              "0.000  1.000  0.000    0.000\n"
              "0.000  0.000  1.000    0.000\n"
              "0.000  0.000  0.000    1.000");
}
