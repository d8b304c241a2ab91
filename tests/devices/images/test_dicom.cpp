// DICOM series: what vrcm writes holds the right tags (checked with GDCM, not with the reader
// under test), reads back with its oblique geometry and fiducials, and every broken series is
// refused with its reason: several series without a choice, missing, duplicate and unevenly
// spaced slices, a mixed series, a sheared (gantry-tilted) one.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <gdcmAttribute.h>
#include <gdcmDirectory.h>
#include <gdcmReader.h>
#include <gdcmScanner.h>
#include <gdcmWriter.h>

#include "control/core/Text.h"
#include "ImageTestSupport.h"
#include "devices/images/VolumeIo.h"

using namespace vrcm;
using vrcm::test::TempDir;
namespace fs = std::filesystem;

namespace {

DicomSeriesWriteOptions uids(const std::string& tag) {
    DicomSeriesWriteOptions o;
    o.studyUid = "2.25.1001";
    o.seriesUid = "2.25.2001" + tag;
    o.frameOfReferenceUid = "2.25.3001";
    o.instanceUidRoot = "2.25.4001" + tag;
    o.seriesDescription = "test " + tag;
    return o;
}

std::vector<double> numbersOf(const char* text) {
    std::string s = text ? text : "";
    std::replace(s.begin(), s.end(), '\\', ' ');
    std::vector<double> v;
    parseNumbers(s, v);
    return v;
}

// Rewrites a file's Image Position (Patient) with GDCM.
void setPosition(const std::string& file, const Vector3d& p) {
    gdcm::Reader r;
    r.SetFileName(file.c_str());
    ASSERT_TRUE(r.Read());
    gdcm::Attribute<0x0020, 0x0032> ipp;
    ipp.SetValue(p.x(), 0);
    ipp.SetValue(p.y(), 1);
    ipp.SetValue(p.z(), 2);
    r.GetFile().GetDataSet().Replace(ipp.GetAsDataElement());
    gdcm::Writer w;
    w.SetFile(r.GetFile());
    w.SetFileName(file.c_str());
    ASSERT_TRUE(w.Write());
}

Vector3d positionOf(const std::string& file) {
    gdcm::Reader r;
    r.SetFileName(file.c_str());
    EXPECT_TRUE(r.Read());
    gdcm::Attribute<0x0020, 0x0032> ipp;
    ipp.SetFromDataElement(r.GetFile().GetDataSet().GetDataElement(ipp.GetTag()));
    return Vector3d(ipp.GetValue(0), ipp.GetValue(1), ipp.GetValue(2));
}

std::string slice(const TempDir& d, const char* sub, int k) {
    return (d.path / sub / format("IM%04d.dcm", k)).string();
}

void expectRefused(const std::string& folder, const std::string& expect, const std::string& series = {}) {
    VolumeReadOptions o;
    o.dicomSeries = series;
    const Result<Volume> r = readVolume(folder, o);
    ASSERT_FALSE(r.ok()) << "read " << folder;
    EXPECT_EQ(r.error().kind, ErrorKind::BadInput);
    EXPECT_NE(r.message().find(expect), std::string::npos) << r.message();
    EXPECT_EQ(r.message().find('\n'), std::string::npos);
}

}  // namespace

TEST(DicomSeries, WrittenTagsSayTheGeometryInLps) {
    const Volume v = test::testVolume();
    TempDir d("dicom-tags");
    ASSERT_TRUE(writeDicomSeries(v, d.file("s"), uids("a")).ok());
    gdcm::Directory dir;
    dir.Load(d.file("s"));
    ASSERT_EQ(dir.GetFilenames().size(), static_cast<std::size_t>(v.size[2]));
    gdcm::Scanner sc;
    const gdcm::Tag ipp(0x0020, 0x0032), iop(0x0020, 0x0037), ps(0x0028, 0x0030), rows(0x0028, 0x0010),
        cols(0x0028, 0x0011), sop(0x0008, 0x0016), mod(0x0008, 0x0060), inst(0x0008, 0x0018);
    for (const gdcm::Tag& t : {ipp, iop, ps, rows, cols, sop, mod, inst}) sc.AddTag(t);
    ASSERT_TRUE(sc.Scan(dir.GetFilenames()));
    for (int k = 0; k < v.size[2]; ++k) {
        const std::string f = slice(d, "s", k + 1);
        const Vector3d expected = v.ijkToLps(Vector3d(0, 0, k));
        const std::vector<double> p = numbersOf(sc.GetValue(f.c_str(), ipp));
        ASSERT_EQ(p.size(), 3u) << f;
        EXPECT_LT((Vector3d(p[0], p[1], p[2]) - expected).norm(), 1e-5) << f;
        const std::vector<double> o = numbersOf(sc.GetValue(f.c_str(), iop));
        ASSERT_EQ(o.size(), 6u);
        EXPECT_LT((Vector3d(o[0], o[1], o[2]) - v.directionLps.col(0)).norm(), 1e-9);
        EXPECT_LT((Vector3d(o[3], o[4], o[5]) - v.directionLps.col(1)).norm(), 1e-9);
        // Pixel Spacing is "row spacing \\ column spacing": along j first, then along i.
        const std::vector<double> s = numbersOf(sc.GetValue(f.c_str(), ps));
        ASSERT_EQ(s.size(), 2u);
        EXPECT_NEAR(s[0], v.spacingMm.y(), 1e-9);
        EXPECT_NEAR(s[1], v.spacingMm.x(), 1e-9);
        EXPECT_EQ(std::string(sc.GetValue(f.c_str(), rows)), std::to_string(v.size[1]));
        EXPECT_EQ(std::string(sc.GetValue(f.c_str(), cols)), std::to_string(v.size[0]));
        EXPECT_EQ(std::string(sc.GetValue(f.c_str(), sop)), "1.2.840.10008.5.1.4.1.1.2");
        EXPECT_EQ(std::string(sc.GetValue(f.c_str(), mod)), "CT");
        EXPECT_EQ(std::string(sc.GetValue(f.c_str(), inst)), "2.25.4001a." + std::to_string(k + 1));
    }
}

TEST(DicomSeries, ReadsBackTheObliqueGeometryAndFiducials) {
    const Volume v = test::testVolume();
    TempDir d("dicom-read");
    ASSERT_TRUE(writeDicomSeries(v, d.file("s"), uids("a")).ok());
    // Shuffle the file names: the order comes from the positions, not the names.
    fs::rename(slice(d, "s", 3), d.file("s/zzz.dcm"));
    fs::rename(slice(d, "s", 17), d.file("s/aaa"));
    const Result<Volume> r = readVolume(d.file("s"));
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r->source.format, "DICOM");
    EXPECT_EQ(r->source.seriesUid, "2.25.2001a");
    EXPECT_EQ(r->source.modality, "CT");
    test::expectSameGeometry(*r, v, 1e-5);
    EXPECT_EQ(r->voxels, v.voxels);
    test::expectSpheresFound(*r, test::testSpheresLps(), 0.25);
    // One file of the series stands for the series.
    const Result<Volume> one = readVolume(slice(d, "s", 5));
    ASSERT_TRUE(one.ok()) << one.message();
    EXPECT_EQ(one->voxels, v.voxels);
}

TEST(DicomSeries, SeveralSeriesAreListedAndChosen) {
    const Volume v = test::testVolume();
    Volume w = v;
    for (float& x : w.voxels) x = -x;
    TempDir d("dicom-two");
    ASSERT_TRUE(writeDicomSeries(v, d.file("a"), uids("a")).ok());
    DicomSeriesWriteOptions ob = uids("b");
    ob.seriesNumber = 2;
    ASSERT_TRUE(writeDicomSeries(w, d.file("b"), ob).ok());
    fs::create_directories(d.file("both"));
    for (const char* sub : {"a", "b"})
        for (const auto& e : fs::directory_iterator(d.path / sub))
            fs::copy_file(e.path(), d.path / "both" / (std::string(sub) + e.path().filename().string()));
    const Result<std::vector<DicomSeriesInfo>> list = listDicomSeries(d.file("both"));
    ASSERT_TRUE(list.ok()) << list.message();
    ASSERT_EQ(list->size(), 2u);
    EXPECT_EQ((*list)[0].uid, "2.25.2001a");
    EXPECT_EQ((*list)[0].files, v.size[2]);
    EXPECT_EQ((*list)[1].seriesNumber, 2);
    EXPECT_EQ((*list)[1].description, "test b");
    expectRefused(d.file("both"), "2 series in the folder; choose one");
    expectRefused(d.file("both"), "no series 'nope'", "nope");
    VolumeReadOptions o;
    o.dicomSeries = "2.25.2001b";
    Result<Volume> r = readVolume(d.file("both"), o);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r->voxels, w.voxels);
    o.dicomSeries = "1";
    r = readVolume(d.file("both"), o);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r->voxels, v.voxels);
}

TEST(DicomSeries, BrokenSeriesAreRefusedWithTheirReason) {
    const Volume v = test::testVolume();
    const Vector3d n = v.directionLps.col(2);
    const double dz = v.spacingMm.z();
    auto fresh = [&](TempDir& d, const char* sub) { ASSERT_TRUE(writeDicomSeries(v, d.file(sub), uids("a")).ok()); };
    TempDir d("dicom-broken");

    fresh(d, "missing");
    fs::remove(slice(d, "missing", 12));
    expectRefused(d.file("missing"), "missing slices: 1 slice(s) missing");

    fresh(d, "duplicate");
    fs::copy_file(slice(d, "duplicate", 9), d.file("duplicate/copy.dcm"));
    expectRefused(d.file("duplicate"), "two slices at the same position");

    fresh(d, "uneven");
    setPosition(slice(d, "uneven", 20), positionOf(slice(d, "uneven", 20)) + 0.4 * dz * n);
    expectRefused(d.file("uneven"), "inconsistent slice spacing");

    fresh(d, "sheared");
    for (int k = 1; k <= v.size[2]; ++k)
        setPosition(slice(d, "sheared", k), positionOf(slice(d, "sheared", k)) + 0.1 * (k - 1) * v.directionLps.col(0));
    expectRefused(d.file("sheared"), "sheared series");

    // A slice of another size in the same series.
    fresh(d, "mixed");
    Volume small = v;
    small.size = {32, 28, 2};
    small.voxels.assign(small.voxelCount(), 0.0f);
    DicomSeriesWriteOptions o = uids("a");
    o.instanceUidRoot = "2.25.9";
    ASSERT_TRUE(writeDicomSeries(small, d.file("small"), o).ok());
    fs::copy_file(slice(d, "small", 1), d.file("mixed/odd.dcm"));
    expectRefused(d.file("mixed"), "mixed series: slices of");

    fs::create_directories(d.file("empty"));
    expectRefused(d.file("empty"), "holds no files");
    fs::create_directories(d.file("notdicom"));
    std::ofstream(d.file("notdicom/readme.txt")) << "hello";
    expectRefused(d.file("notdicom"), "no DICOM files");

    // The writer refuses a folder that already holds files.
    EXPECT_FALSE(writeDicomSeries(v, d.file("missing"), uids("a")).ok());
}
