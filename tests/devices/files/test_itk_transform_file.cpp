// ITK transform files as Slicer reads and writes them for a linear transform node: the LPS/RAS
// flip and the from-parent inverse, a hand-made file in Slicer's form, centred transforms,
// composites and every refusal. (tests/devices/images also checks the files with ITK's reader.)
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <Eigen/Geometry>
#include <Eigen/LU>

#include "devices/files/ItkTransformFile.h"

using namespace vrcm;

namespace {

std::string dataFile(const char* name) {
    return (std::filesystem::path(VRCM_TEST_DIR) / "devices" / "files" / "data" / name).string();
}

std::string tempPath(const std::string& name) {
    return (std::filesystem::temp_directory_path() / ("vrcm-tfm-" + std::to_string(::getpid()) + "-" + name)).string();
}

std::string slurp(const std::string& path) {
    std::ifstream f(path);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

}  // namespace

TEST(ItkTransformFile, ReadsAHandMadeFileInSlicersForm) {
    // The node's transform to parent (RAS): 90 degrees about S, then (10, 20, 30). Slicer writes
    // its inverse in LPS: inverse = (R^T, -R^T t) = ([[0,1,0],[-1,0,0],[0,0,1]], (-20, 10, -30));
    // F . F leaves this R^T as it is and flips the translation's x and y: (20, -10, -30).
    const Result<Pose> p = readRigidTransformFile(dataFile("slicer-rotz90.tfm"));
    ASSERT_TRUE(p.ok()) << p.message();
    const Pose expected = makePose(rotationFromAxisAngleDeg(Vector3d::UnitZ(), 90), Vector3d(10, 20, 30));
    EXPECT_LT((p->matrix() - expected.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ItkTransformFile, WritesSlicersFormAndReadsItBack) {
    const Pose imageToTracker =
        makePose(rotationFromAxisAngleDeg(Vector3d(0.2, -0.7, 1.0), 63.5), Vector3d(-12.25, 140.5, -310.125));
    const std::string path = tempPath("ImageToTracker.tfm");
    ASSERT_TRUE(writeRigidTransformFile(path, imageToTracker, {"made by a test", "second\nline"}).ok());
    const std::string text = slurp(path);
    EXPECT_EQ(text.rfind("#Insight Transform File V1.0\n", 0), 0u) << text;
    EXPECT_NE(text.find("# made by a test\n# second line\n#Transform 0\nTransform: AffineTransform_double_3_3\n"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find("\nFixedParameters: 0 0 0\n"), std::string::npos);
    // The parameters are F inverse(M) F, row-major matrix then translation.
    const Eigen::Matrix4d stored = flipLpsRas(imageToTracker.matrix().inverse());
    const Result<Eigen::Matrix4d> parsed = parseItkTransformText(text);
    ASSERT_TRUE(parsed.ok());
    EXPECT_LT((*parsed - stored).cwiseAbs().maxCoeff(), 1e-12);
    const Result<Pose> back = readRigidTransformFile(path);
    std::remove(path.c_str());
    ASSERT_TRUE(back.ok()) << back.message();
    EXPECT_LT((back->matrix() - imageToTracker.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ItkTransformFile, AppliesTheCentreAndReadsOtherLinearClasses) {
    // x' = A (x - c) + t + c.
    const Result<Eigen::Matrix4d> m = parseItkTransformText(
        "#Insight Transform File V1.0\n#Transform 0\nTransform: AffineTransform_float_3_3\n"
        "Parameters: 2 0 0 0 1 0 0 0 1 1 2 3\nFixedParameters: 10 0 0\n");
    ASSERT_TRUE(m.ok()) << m.message();
    EXPECT_EQ(Vector3d(m->topRightCorner<3, 1>()), Vector3d(1 + 10 - 20, 2, 3));
    // A composite holding one transform, as ITK writes a composite.
    const Result<Eigen::Matrix4d> c = parseItkTransformText(
        "#Insight Transform File V1.0\n#Transform 0\nTransform: CompositeTransform_double_3_3\n#Transform 1\n"
        "Transform: TranslationTransform_double_3_3\nParameters: 5 6 7\nFixedParameters:\n");
    ASSERT_TRUE(c.ok()) << c.message();
    EXPECT_EQ(Vector3d(c->topRightCorner<3, 1>()), Vector3d(5, 6, 7));
    // A versor of 90 degrees about z: (0, 0, sin 45).
    const Result<Eigen::Matrix4d> v = parseItkTransformText(
        "Transform: VersorRigid3DTransform_double_3_3\nParameters: 0 0 0.70710678118654757 0 0 0\n"
        "FixedParameters: 0 0 0\n");
    ASSERT_TRUE(v.ok()) << v.message();
    EXPECT_LT((v->topLeftCorner<3, 3>() - rotationFromAxisAngleDeg(Vector3d::UnitZ(), 90)).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(ItkTransformFile, RefusesWhatItCannotRead) {
    struct Case {
        const char* text;
        const char* expect;
    } cases[] = {
        {"#Insight Transform File V1.0\n", "no transform"},
        {"Transform: AffineTransform_double_2_2\nParameters: 1 0 0 1 0 0\n", "not a 3-D transform"},
        {"Transform: AffineTransform_double_3_3_3\n", "is not <Class>_<double|float>_<dim>_<dim>"},
        {"Transform: AffineTransform_long_3_3\n", "is not <Class>"},
        {"Transform: Affine-Transform_double_3_3\n", "is not <Class>"},
        {"Transform: _double_3_3\n", "is not <Class>"},
        {"Transform: AffineTransform_double_3_x\n", "is not <Class>"},
        {"Transform: AffineTransform_double_3_\n", "is not <Class>"},
        {"Transform: BSplineTransform_double_3_3\nParameters: 1\nFixedParameters: 1\n",
         "not a linear transform"},
        {"Transform: AffineTransform_double_3_3\nParameters: 1 0 0\nFixedParameters: 0 0 0\n",
         "3 parameters, 12"},
        {"Parameters: 1 0 0\n", "before any Transform"},
        {"Transform: AffineTransform_double_3_3\nParameters: 1 0 0 0 1 0 0 0 one 0 0 0\n",
         "are not numbers"},
        {"Transform: IdentityTransform_double_3_3\nTransform: IdentityTransform_double_3_3\n",
         "2 transforms in one file"},
        {"Transform: AffineTransform_double_3_3\nwhat is this\n", "expected 'Name: value'"},
        {"Transform: AffineTransform_double_3_3\nComponentTransformFile: a.tfm\n", "unknown entry"},
    };
    for (const Case& c : cases) {
        const Result<Eigen::Matrix4d> r = parseItkTransformText(c.text, "t.tfm");
        ASSERT_FALSE(r.ok()) << c.text;
        EXPECT_NE(r.message().find(c.expect), std::string::npos) << r.message();
    }
    // A scaled matrix is not an ImageToTracker.
    const std::string path = tempPath("scaled.tfm");
    Eigen::Matrix4d s = Eigen::Matrix4d::Identity();
    s(0, 0) = 1.1;
    ASSERT_TRUE(writeSlicerTransformFile(path, s).ok());
    EXPECT_TRUE(readSlicerTransformFile(path).ok());
    const Result<Pose> r = readRigidTransformFile(path);
    std::remove(path.c_str());
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("not a rigid transform"), std::string::npos) << r.message();
    EXPECT_EQ(readRigidTransformFile("/nonexistent.tfm").error().kind, ErrorKind::Io);
}
