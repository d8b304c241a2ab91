// Interoperation: ITK's own transform reader (the one 3D Slicer uses) reads vrcm's .tfm files
// to the transform vrcm meant, and vrcm reads the linear classes ITK writes as ITK does; the
// phantom's files agree with each other and with the scenario (volumes, markups, placement),
// and the same inputs write the same bytes.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include <itkMatrixOffsetTransformBase.h>
#include <itkTransformFactoryBase.h>
#include <itkTransformFileReader.h>
#include <itkTranslationTransform.h>
#include <itkTxtTransformIOFactory.h>

#include "control/registration/PointRegistration.h"
#include "devices/files/ItkTransformFile.h"
#include "devices/files/MarkupsFile.h"
#include "devices/files/ScenarioFile.h"
#include "ImageTestSupport.h"
#include "devices/images/PhantomFiles.h"
#include "devices/images/VolumeIo.h"

using namespace vrcm;
using vrcm::test::TempDir;
namespace fs = std::filesystem;

namespace {

// ITK's reading of a transform file: x' = M x + offset, as a 4x4 matrix.
Eigen::Matrix4d readWithItk(const std::string& path) {
    static const bool registered = [] {
        itk::TransformFactoryBase::RegisterDefaultTransforms();
        itk::TxtTransformIOFactory::RegisterOneFactory();
        return true;
    }();
    (void)registered;
    auto reader = itk::TransformFileReaderTemplate<double>::New();
    reader->SetFileName(path);
    reader->Update();
    using Linear = itk::MatrixOffsetTransformBase<double, 3, 3>;
    itk::TransformBaseTemplate<double>* base = reader->GetTransformList()->front().GetPointer();
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    if (auto* shift = dynamic_cast<itk::TranslationTransform<double, 3>*>(base)) {
        for (unsigned r = 0; r < 3; ++r) m(r, 3) = shift->GetOffset()[r];
        return m;
    }
    auto* t = dynamic_cast<Linear*>(base);
    EXPECT_NE(t, nullptr) << base->GetNameOfClass();
    if (!t) return m;
    for (unsigned r = 0; r < 3; ++r) {
        for (unsigned c = 0; c < 3; ++c) m(r, c) = t->GetMatrix()[r][c];
        m(r, 3) = t->GetOffset()[r];
    }
    return m;
}

std::string slurp(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

std::map<std::string, std::string> treeBytes(const fs::path& root) {
    std::map<std::string, std::string> m;
    for (const auto& e : fs::recursive_directory_iterator(root))
        if (e.is_regular_file()) m[fs::relative(e.path(), root).string()] = slurp(e.path());
    return m;
}

}  // namespace

TEST(Interop, ItkReadsVrcmTransformFilesAsSlicerWould) {
    TempDir d("tfm");
    const Pose imageToTracker =
        makePose(rotationFromAxisAngleDeg(Vector3d(-0.3, 0.8, 0.5), 141), Vector3d(31.5, -220.25, 17));
    ASSERT_TRUE(writeRigidTransformFile(d.file("ImageToTracker.tfm"), imageToTracker, {"provenance comment"}).ok());
    // What ITK reads is the from-parent transform in LPS: F inverse(M) F.
    const Eigen::Matrix4d itk = readWithItk(d.file("ImageToTracker.tfm"));
    EXPECT_LT((itk - flipLpsRas(imageToTracker.matrix().inverse())).cwiseAbs().maxCoeff(), 1e-12);
    // And Slicer's conversion of it (RAS, then inverted to the node's transform to parent) is M.
    EXPECT_LT((flipLpsRas(itk).inverse() - imageToTracker.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Interop, VrcmReadsItksLinearClassesAsItkDoes) {
    TempDir d("tfm-classes");
    const char* files[] = {
        "Transform: Euler3DTransform_double_3_3\nParameters: 0.3 -0.5 1.1 10 -4 2\nFixedParameters: 5 -6 7 0\n",
        "Transform: Euler3DTransform_double_3_3\nParameters: 0.3 -0.5 1.1 10 -4 2\nFixedParameters: 5 -6 7 1\n",
        "Transform: VersorRigid3DTransform_double_3_3\nParameters: 0.1 -0.2 0.3 1 2 3\nFixedParameters: -8 4 12\n",
        "Transform: Similarity3DTransform_double_3_3\nParameters: 0.1 0.2 -0.3 1 2 3 1.25\nFixedParameters: 3 3 3\n",
        "Transform: AffineTransform_double_3_3\nParameters: 1 0.1 0 -0.1 1 0 0 0 1.2 4 5 6\nFixedParameters: 1 2 3\n",
        "Transform: Rigid3DTransform_double_3_3\nParameters: 0 -1 0 1 0 0 0 0 1 4 5 6\nFixedParameters: 1 2 3\n",
        "Transform: TranslationTransform_double_3_3\nParameters: 4 5 6\nFixedParameters:\n",
        "#Insight Transform File V1.0\n#Transform 0\nTransform: CompositeTransform_double_3_3\n#Transform 1\n"
        "Transform: AffineTransform_double_3_3\nParameters: 0 1 0 -1 0 0 0 0 1 7 8 9\nFixedParameters: 0 0 0\n",
    };
    int i = 0;
    for (const char* text : files) {
        SCOPED_TRACE(text);
        const std::string path = d.file("t" + std::to_string(i++) + ".tfm");
        std::ofstream(path) << "#Insight Transform File V1.0\n#Transform 0\n" << text;
        const Result<Eigen::Matrix4d> ours = parseItkTransformText(
            std::string("#Insight Transform File V1.0\n#Transform 0\n") + text, path);
        ASSERT_TRUE(ours.ok()) << ours.message();
        if (std::string(text).find("Composite") != std::string::npos) continue;  // ITK reads a composite as a list
        EXPECT_LT((*ours - readWithItk(path)).cwiseAbs().maxCoeff(), 1e-12);
    }
}

TEST(Interop, PhantomFilesAgreeWithEachOtherAndTheScenario) {
    const Scenario s = loadScenario("table1-set1");
    PhantomOptions o;
    o.obliqueDeg = 15;
    o.spacingMm = Vector3d(1.4, 1.2, 2.0);  // coarse: a quick test
    o.seed = 3;
    const Result<PhantomDesign> design = designPhantom(s, o);
    ASSERT_TRUE(design.ok()) << design.message();
    const Volume volume = renderPhantom(*design);
    TempDir d("phantom");
    const std::string out = d.file("ph");
    ASSERT_TRUE(writePhantomFiles(*design, volume, out, 0.5).ok());

    // The three volume files hold the same geometry and voxels (int16).
    Volume rounded = volume;
    for (float& x : rounded.voxels) x = std::nearbyint(x);
    for (const char* name : {"phantom.nrrd", "phantom.nii.gz", "dicom"}) {
        SCOPED_TRACE(name);
        const Result<Volume> r = readVolume(out + "/" + name);
        ASSERT_TRUE(r.ok()) << r.message();
        test::expectSameGeometry(*r, volume, 1e-3);
        EXPECT_EQ(r->voxels, rounded.voxels);
    }
    // Fiducials detected in the DICOM series at the markups' positions.
    const Result<Markups> fiducials = readFiducialList(out + "/fiducials.mrk.json");
    ASSERT_TRUE(fiducials.ok()) << fiducials.message();
    std::vector<Vector3d> lps;
    for (const MarkupsPoint& p : fiducials->points) lps.push_back(rasToLps(p.ras));
    test::expectSpheresFound(*readVolume(out + "/dicom"), lps, 0.4);
    // The plan maps onto the scenario through the true ImageToTracker.
    const Result<Pose> t = readRigidTransformFile(out + "/ImageToTracker.tfm");
    ASSERT_TRUE(t.ok()) << t.message();
    const Result<ImagePlan> plan = readImagePlan(out + "/plan.mrk.json");
    ASSERT_TRUE(plan.ok()) << plan.message();
    const Plan inTracker = trackerPlan(*plan, *t);
    EXPECT_LT((inTracker.entryMm - s.plan.entryMm).norm(), 1e-9);
    EXPECT_LT((inTracker.targetMm - s.plan.targetMm).norm(), 1e-9);
    // Registering the touched fiducials recovers the placement to within the touch error.
    const Result<Markups> touched = readFiducialList(out + "/tracker-fiducials.mrk.json");
    ASSERT_TRUE(touched.ok());
    const Result<FiducialPairs> pairs = pairFiducialLists(*fiducials, *touched);
    ASSERT_TRUE(pairs.ok());
    EXPECT_EQ(pairs->method, "label");
    const Result<RigidRegistration> reg = registerPointsRigid(pairs->imageRas, pairs->tracker);
    ASSERT_TRUE(reg.ok());
    EXPECT_LT(reg->freMm, 1.0);
    EXPECT_LT((reg->movingToFixed * plan->targetRas - s.plan.targetMm).norm(), 1.5);

    // The same inputs write the same bytes; a previous phantom is replaced, other folders are not.
    const std::string again = d.file("again");
    ASSERT_TRUE(writePhantomFiles(*design, volume, again, 0.5).ok());
    EXPECT_TRUE(treeBytes(out) == treeBytes(again));
    ASSERT_TRUE(writePhantomFiles(*design, volume, out, 0.5).ok());
    fs::create_directories(d.file("other"));
    std::ofstream(d.file("other/notes.txt")) << "mine";
    const Status refused = writePhantomFiles(*design, volume, d.file("other"), 0.5);
    ASSERT_FALSE(refused.ok());
    EXPECT_NE(refused.message().find("not a vrcm phantom"), std::string::npos) << refused.message();
    EXPECT_TRUE(fs::exists(d.file("other/notes.txt")));
    for (const auto& e : fs::directory_iterator(d.path))
        EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
}
