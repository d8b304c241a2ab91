// NRRD, NIfTI and MetaImage: the geometry of each reader against a generated oblique volume
// with known sphere positions (written by vrcm, read back), and against files made here byte
// by byte, independent of ITK's writers: NRRD with an LPS and a RAS "space" (raw and gzip),
// NIfTI-1 with its qform and sform in RAS, MetaImage with its TransformMatrix. Then every
// refusal, each one message and no volume.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <fstream>

#include <Eigen/Geometry>
#include <zlib.h>

#include "control/core/Text.h"
#include "ImageTestSupport.h"
#include "devices/images/VolumeIo.h"

using namespace vrcm;
using vrcm::test::TempDir;

namespace {

// A small grid with one hot voxel: geometry in any frame, voxels int16.
struct Grid {
    int nx = 12, ny = 10, nz = 8;
    Vector3d spacing{0.8, 1.3, 2.5};
    Matrix3d direction = rotationFromAxisAngleDeg(Vector3d(1, -0.4, 0.7), 33);  // columns: i, j, k
    Vector3d origin{-21.5, 37.25, 104.0};
    int hi = 7, hj = 3, hk = 5;  // the hot voxel
    std::vector<std::int16_t> data() const {
        std::vector<std::int16_t> d(static_cast<std::size_t>(nx * ny * nz), 0);
        d[static_cast<std::size_t>(hi + nx * (hj + ny * hk))] = 1000;
        return d;
    }
    Vector3d hotIn(const Matrix3d& dir, const Vector3d& org) const {
        return org + dir * spacing.cwiseProduct(Vector3d(hi, hj, hk));
    }
};

Matrix3d flip() { return Eigen::Vector3d(-1, -1, 1).asDiagonal(); }

std::string nrrdVector(const Vector3d& v) { return "(" + shortest(v.x()) + "," + shortest(v.y()) + "," + shortest(v.z()) + ")"; }

std::string bytesOf(const std::vector<std::int16_t>& d) {
    return std::string(reinterpret_cast<const char*>(d.data()), d.size() * sizeof(std::int16_t));
}

std::string gzipped(const std::string& raw) {
    z_stream z{};
    EXPECT_EQ(deflateInit2(&z, 6, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY), Z_OK);
    std::string out(raw.size() + 1024, '\0');
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(raw.data()));
    z.avail_in = static_cast<uInt>(raw.size());
    z.next_out = reinterpret_cast<Bytef*>(out.data());
    z.avail_out = static_cast<uInt>(out.size());
    EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
    out.resize(z.total_out);
    deflateEnd(&z);
    return out;
}

void writeBytes(const std::string& path, const std::string& bytes) {
    std::ofstream f(path, std::ios::binary);
    f << bytes;
}

// A NRRD written by hand: directions and origin given in `space` coordinates.
std::string nrrd(const Grid& g, const std::string& space, const Matrix3d& dirInSpace, const Vector3d& originInSpace,
                 bool gzip) {
    std::string h = "NRRD0004\n# made by hand in test_volume_files.cpp\ntype: short\ndimension: 3\nspace: " + space +
                    "\nsizes: " + std::to_string(g.nx) + " " + std::to_string(g.ny) + " " + std::to_string(g.nz) +
                    "\nspace directions: ";
    for (int a = 0; a < 3; ++a) h += nrrdVector(dirInSpace.col(a) * g.spacing[a]) + (a < 2 ? " " : "\n");
    h += "kinds: domain domain domain\nendian: little\nencoding: " + std::string(gzip ? "gzip" : "raw") +
         "\nspace origin: " + nrrdVector(originInSpace) + "\n\n";
    const std::string raw = bytesOf(g.data());
    return h + (gzip ? gzipped(raw) : raw);
}

template <class T>
void put(std::string& b, std::size_t at, T v) {
    std::memcpy(&b[at], &v, sizeof v);
}

// A NIfTI-1 single file (.nii) written by hand: qform and/or sform in RAS.
std::string nifti(const Grid& g, const Matrix3d& dirRas, const Vector3d& originRas, bool qform, bool sform) {
    std::string b(352, '\0');
    put<std::int32_t>(b, 0, 348);
    const std::int16_t dim[8] = {3, static_cast<std::int16_t>(g.nx), static_cast<std::int16_t>(g.ny),
                                 static_cast<std::int16_t>(g.nz), 1, 1, 1, 1};
    for (int i = 0; i < 8; ++i) put<std::int16_t>(b, 40 + 2 * static_cast<std::size_t>(i), dim[i]);
    put<std::int16_t>(b, 70, 4);   // DT_INT16
    put<std::int16_t>(b, 72, 16);  // bitpix
    const float pixdim[8] = {1.0f, static_cast<float>(g.spacing.x()), static_cast<float>(g.spacing.y()),
                             static_cast<float>(g.spacing.z()), 1, 1, 1, 1};  // pixdim[0] = qfac = 1
    for (int i = 0; i < 8; ++i) put<float>(b, 76 + 4 * static_cast<std::size_t>(i), pixdim[i]);
    put<float>(b, 108, 352.0f);  // vox_offset
    put<float>(b, 112, 1.0f);    // scl_slope
    put<float>(b, 116, 0.0f);    // scl_inter
    b[123] = 2;                  // xyzt_units: mm
    put<std::int16_t>(b, 252, qform ? 1 : 0);  // NIFTI_XFORM_SCANNER_ANAT
    put<std::int16_t>(b, 254, sform ? 1 : 0);
    Eigen::Quaterniond q(dirRas);
    if (q.w() < 0) q.coeffs() = -q.coeffs();
    put<float>(b, 256, static_cast<float>(q.x()));
    put<float>(b, 260, static_cast<float>(q.y()));
    put<float>(b, 264, static_cast<float>(q.z()));
    for (int a = 0; a < 3; ++a) put<float>(b, 268 + 4 * static_cast<std::size_t>(a), static_cast<float>(originRas[a]));
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            put<float>(b, 280 + 16 * static_cast<std::size_t>(r) + 4 * static_cast<std::size_t>(c),
                       static_cast<float>(c < 3 ? dirRas(r, c) * g.spacing[c] : originRas[r]));
    std::memcpy(&b[344], "n+1\0", 4);
    return b + bytesOf(g.data());
}

void expectGrid(const Result<Volume>& r, const Grid& g, const Matrix3d& dirLps, const Vector3d& originLps, double tol) {
    ASSERT_TRUE(r.ok()) << r.message();
    const Volume& v = *r;
    EXPECT_EQ(v.size, (std::array<int, 3>{g.nx, g.ny, g.nz}));
    EXPECT_LT((v.spacingMm - g.spacing).cwiseAbs().maxCoeff(), tol);
    EXPECT_LT((v.directionLps - dirLps).cwiseAbs().maxCoeff(), tol) << v.directionLps;
    EXPECT_LT((v.originLps - originLps).cwiseAbs().maxCoeff(), tol) << v.originLps.transpose();
    EXPECT_EQ(v.at(g.hi, g.hj, g.hk), 1000.0f);
    // The hot voxel sits where the file's geometry puts it.
    EXPECT_LT((v.ijkToLps(Vector3d(g.hi, g.hj, g.hk)) - g.hotIn(dirLps, originLps)).norm(), 10 * tol);
    EXPECT_EQ(v.source.storedType, PixelType::Int16);
}

}  // namespace

TEST(VolumeFiles, EachFormatKeepsTheObliqueGeometryAndTheFiducials) {
    const Volume truth = test::testVolume();
    ASSERT_TRUE(truth.validate().ok());
    ASSERT_GT(truth.obliquityDeg(), 5.0);
    TempDir dir("formats");
    struct Case {
        const char* name;
        const char* format;
        double tol;  // NIfTI stores its geometry as float32
    } cases[] = {{"v.nrrd", "NRRD", 1e-9}, {"v.nii", "NIfTI", 2e-5}, {"v.nii.gz", "NIfTI", 2e-5}, {"v.mha", "MetaImage", 1e-5}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        ASSERT_TRUE(writeVolume(truth, dir.file(c.name), PixelType::Int16).ok());
        const Result<Volume> r = readVolume(dir.file(c.name));
        ASSERT_TRUE(r.ok()) << r.message();
        EXPECT_EQ(r->source.format, c.format);
        EXPECT_EQ(r->source.storedType, PixelType::Int16);
        test::expectSameGeometry(*r, truth, c.tol * 100);
        EXPECT_EQ(r->voxels, truth.voxels);
        test::expectSpheresFound(*r, test::testSpheresLps(), 0.25);
    }
    // The gzip NRRD is compressed (much smaller than the raw voxels).
    EXPECT_LT(std::filesystem::file_size(dir.file("v.nrrd")), truth.voxelCount());
    // No temporary file left behind.
    for (const auto& e : std::filesystem::directory_iterator(dir.path))
        EXPECT_EQ(e.path().filename().string().rfind(".partial", 0), std::string::npos) << e.path();
}

TEST(VolumeFiles, HandMadeNrrdInLpsAndRasRawAndGzip) {
    const Grid g;
    TempDir dir("nrrd");
    for (bool gzip : {false, true}) {
        SCOPED_TRACE(gzip ? "gzip" : "raw");
        // LPS space: taken as it is.
        writeBytes(dir.file("lps.nrrd"), nrrd(g, "left-posterior-superior", g.direction, g.origin, gzip));
        expectGrid(readVolume(dir.file("lps.nrrd")), g, g.direction, g.origin, 1e-9);
        // RAS space (as some tools write): the same numbers mean x and y negated in LPS.
        writeBytes(dir.file("ras.nrrd"), nrrd(g, "right-anterior-superior", g.direction, g.origin, gzip));
        expectGrid(readVolume(dir.file("ras.nrrd")), g, flip() * g.direction, flip() * g.origin, 1e-9);
    }
}

TEST(VolumeFiles, HandMadeNiftiQformAndSformAreRas) {
    const Grid g;
    TempDir dir("nifti");
    struct Case {
        bool qform, sform;
    } cases[] = {{true, true}, {false, true}, {true, false}};
    for (const Case& c : cases) {
        SCOPED_TRACE(std::string(c.qform ? "qform " : "") + (c.sform ? "sform" : ""));
        writeBytes(dir.file("v.nii"), nifti(g, g.direction, g.origin, c.qform, c.sform));
        // NIfTI's world is RAS: in LPS, x and y negated (float32 header: 1e-5).
        expectGrid(readVolume(dir.file("v.nii")), g, flip() * g.direction, flip() * g.origin, 2e-5);
    }
}

TEST(VolumeFiles, HandMadeMetaImageIsLps) {
    const Grid g;
    TempDir dir("mhd");
    std::string h = "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n"
                    "CompressedData = False\nTransformMatrix =";
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) h += " " + shortest(g.direction(r, c));  // axis i, then j, then k
    h += "\nOffset = " + shortest(g.origin.x()) + " " + shortest(g.origin.y()) + " " + shortest(g.origin.z()) +
         "\nCenterOfRotation = 0 0 0\nElementSpacing = " + shortest(g.spacing.x()) + " " + shortest(g.spacing.y()) +
         " " + shortest(g.spacing.z()) + "\nDimSize = " + std::to_string(g.nx) + " " + std::to_string(g.ny) + " " +
         std::to_string(g.nz) + "\nElementType = MET_SHORT\nElementDataFile = v.raw\n";
    writeBytes(dir.file("v.mhd"), h);
    writeBytes(dir.file("v.raw"), bytesOf(g.data()));
    expectGrid(readVolume(dir.file("v.mhd")), g, g.direction, g.origin, 1e-9);
}

TEST(VolumeFiles, RefusalsAreOneMessageAndNoVolume) {
    const Grid g;
    TempDir dir("refuse");
    auto expectRefused = [&](const std::string& path, const std::string& expect, ErrorKind kind = ErrorKind::BadInput) {
        const Result<Volume> r = readVolume(path);
        ASSERT_FALSE(r.ok()) << path;
        EXPECT_EQ(r.error().kind, kind);
        EXPECT_NE(r.message().find(expect), std::string::npos) << r.message();
        EXPECT_EQ(r.message().find('\n'), std::string::npos);
    };
    expectRefused(dir.file("none.nrrd"), "no such file", ErrorKind::Io);
    writeBytes(dir.file("x.png"), "png");
    expectRefused(dir.file("x.png"), "unknown volume format");

    // Truncated data: the header promises more voxels than the file holds.
    std::string t = nrrd(g, "left-posterior-superior", g.direction, g.origin, false);
    t.resize(t.size() - 100);
    writeBytes(dir.file("truncated.nrrd"), t);
    expectRefused(dir.file("truncated.nrrd"), "truncated.nrrd: cannot read NRRD");

    writeBytes(dir.file("flat.nrrd"), "NRRD0004\ntype: short\ndimension: 2\nsizes: 4 4\nencoding: raw\nendian: little\n\n" +
                                          std::string(32, '\0'));
    expectRefused(dir.file("flat.nrrd"), "a 2-D image, not a volume");

    writeBytes(dir.file("time.nrrd"), "NRRD0004\ntype: short\ndimension: 4\nsizes: 4 4 4 2\nencoding: raw\n"
                                          "endian: little\n\n" +
                                          std::string(256, '\0'));
    expectRefused(dir.file("time.nrrd"), "holding 2 volumes");

    writeBytes(dir.file("rgb.nrrd"), "NRRD0004\ntype: unsigned char\ndimension: 4\nsizes: 3 4 4 4\n"
                                         "kinds: RGB-color domain domain domain\nencoding: raw\n\n" +
                                         std::string(192, '\0'));
    expectRefused(dir.file("rgb.nrrd"), "unsupported pixel type");

    writeBytes(dir.file("garbage.nii"), std::string(400, 'x'));
    expectRefused(dir.file("garbage.nii"), "garbage.nii");

    // A sheared grid (NRRD space directions not perpendicular).
    Grid s;
    s.direction.col(1) = (s.direction.col(1) + 0.3 * s.direction.col(0)).normalized();
    writeBytes(dir.file("sheared.nrrd"), nrrd(s, "left-posterior-superior", s.direction, s.origin, false));
    expectRefused(dir.file("sheared.nrrd"), "not orthonormal");

    // Writing refuses formats it does not write and leaves nothing.
    const Volume v = test::testVolume();
    EXPECT_FALSE(writeVolume(v, dir.file("v.png")).ok());
    EXPECT_FALSE(writeVolume(v, dir.file("v.nrrd"), PixelType::Float64).ok());
    EXPECT_FALSE(std::filesystem::exists(dir.file("v.nrrd")));
}
