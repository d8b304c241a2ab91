// DICOM series: GDCM's Scanner reads the few header fields of every file in a folder (no pixel
// data), vrcm groups them by Series Instance UID and checks the chosen series' geometry
// itself (sorted along the slice normal; same size, orientation and pixel spacing; no
// duplicate, missing or unevenly spaced slices; no shear), then ITK's ImageSeriesReader with
// GDCMImageIO reads the voxels in that order (rescale slope and intercept applied). ITK would
// accept an uneven series with a warning and an averaged spacing: a wrong geometry is worse
// than a refusal, so the checks come first. Writing: one CT Image Storage file per slice
// through GDCMImageIO, every UID given by the caller (the same inputs give the same files).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <numeric>
#include <system_error>

#include <gdcmDirectory.h>
#include <gdcmScanner.h>
#include <gdcmTrace.h>
#include <itkGDCMImageIO.h>
#include <itkImageFileWriter.h>
#include <itkImageSeriesReader.h>
#include <itkMetaDataObject.h>

#include "control/core/Text.h"
#include "devices/images/ItkVolume.h"
#include "devices/images/VolumeIo.h"

namespace vrcm {

namespace images {

void silenceToolkits() {
    itk::Object::GlobalWarningDisplayOff();
    gdcm::Trace::WarningOff();
    gdcm::Trace::ErrorOff();
    gdcm::Trace::DebugOff();
}

}  // namespace images

namespace {

namespace fs = std::filesystem;

const gdcm::Tag kSeriesUid(0x0020, 0x000e), kSeriesNumber(0x0020, 0x0011), kSeriesDescription(0x0008, 0x103e),
    kModality(0x0008, 0x0060), kPosition(0x0020, 0x0032), kOrientation(0x0020, 0x0037), kRows(0x0028, 0x0010),
    kColumns(0x0028, 0x0011), kPixelSpacing(0x0028, 0x0030), kFrames(0x0028, 0x0008), kSamples(0x0028, 0x0002),
    kInstance(0x0020, 0x0013);

std::string trim(const char* v) {
    if (!v) return {};
    std::string s(v);
    const std::size_t b = s.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) return {};
    const std::size_t e = s.find_last_not_of(std::string(" \t\r\n\0", 5));
    return s.substr(b, e - b + 1);
}

// A DICOM multi-valued decimal string ("1.5\\-2\\3") as numbers; false when not all parse.
bool numbers(const std::string& text, std::vector<double>& out) {
    std::string s = text;
    std::replace(s.begin(), s.end(), '\\', ' ');
    return parseNumbers(s, out);
}

struct Slice {
    std::string file;
    std::string seriesUid, description, modality;
    int seriesNumber = -1, instance = 0, rows = 0, columns = 0, frames = 1, samples = 1;
    bool hasPosition = false, hasOrientation = false, hasSpacing = false;
    Vector3d position = Vector3d::Zero();
    Vector3d row = Vector3d::Zero(), column = Vector3d::Zero();  // IOP: along i, along j
    double rowSpacing = 0.0, columnSpacing = 0.0;                 // PixelSpacing[0], [1]
    double s = 0.0;                                               // position along the normal
};

int integer(const std::string& t, int fallback) {
    double v = 0.0;
    return parseNumber(t, v) ? static_cast<int>(v) : fallback;
}

Result<std::vector<Slice>> scanFolder(const std::string& folder) {
    gdcm::Directory dir;
    dir.Load(folder, true);
    const gdcm::Directory::FilenamesType& files = dir.GetFilenames();
    if (files.empty()) return Error{ErrorKind::BadInput, folder + ": the folder holds no files"};
    gdcm::Scanner scanner;
    for (const gdcm::Tag& t : {kSeriesUid, kSeriesNumber, kSeriesDescription, kModality, kPosition, kOrientation,
                               kRows, kColumns, kPixelSpacing, kFrames, kSamples, kInstance})
        scanner.AddTag(t);
    if (!scanner.Scan(files)) return Error{ErrorKind::BadInput, folder + ": the folder could not be scanned"};
    std::vector<Slice> slices;
    for (const std::string& f : files) {
        if (!scanner.IsKey(f.c_str())) continue;  // not a DICOM file
        Slice s;
        s.file = f;
        s.seriesUid = trim(scanner.GetValue(f.c_str(), kSeriesUid));
        s.description = trim(scanner.GetValue(f.c_str(), kSeriesDescription));
        s.modality = trim(scanner.GetValue(f.c_str(), kModality));
        s.seriesNumber = integer(trim(scanner.GetValue(f.c_str(), kSeriesNumber)), -1);
        s.instance = integer(trim(scanner.GetValue(f.c_str(), kInstance)), 0);
        s.rows = integer(trim(scanner.GetValue(f.c_str(), kRows)), 0);
        s.columns = integer(trim(scanner.GetValue(f.c_str(), kColumns)), 0);
        s.frames = integer(trim(scanner.GetValue(f.c_str(), kFrames)), 1);
        s.samples = integer(trim(scanner.GetValue(f.c_str(), kSamples)), 1);
        std::vector<double> v;
        if (numbers(trim(scanner.GetValue(f.c_str(), kPosition)), v) && v.size() == 3) {
            s.hasPosition = true;
            s.position = Vector3d(v[0], v[1], v[2]);
        }
        if (numbers(trim(scanner.GetValue(f.c_str(), kOrientation)), v) && v.size() == 6) {
            s.hasOrientation = true;
            s.row = Vector3d(v[0], v[1], v[2]);
            s.column = Vector3d(v[3], v[4], v[5]);
        }
        if (numbers(trim(scanner.GetValue(f.c_str(), kPixelSpacing)), v) && v.size() == 2) {
            s.hasSpacing = true;
            s.rowSpacing = v[0];
            s.columnSpacing = v[1];
        }
        slices.push_back(s);
    }
    if (slices.empty()) return Error{ErrorKind::BadInput, folder + ": no DICOM files in the folder"};
    return slices;
}

std::vector<DicomSeriesInfo> groupSeries(const std::vector<Slice>& slices) {
    std::map<std::string, DicomSeriesInfo> byUid;
    for (const Slice& s : slices) {
        DicomSeriesInfo& i = byUid[s.seriesUid];
        i.uid = s.seriesUid;
        ++i.files;
        if (i.files == 1) {
            i.seriesNumber = s.seriesNumber;
            i.description = s.description;
            i.modality = s.modality;
        }
    }
    std::vector<DicomSeriesInfo> out;
    for (auto& [uid, info] : byUid) out.push_back(info);
    std::stable_sort(out.begin(), out.end(), [](const DicomSeriesInfo& a, const DicomSeriesInfo& b) {
        return a.seriesNumber != b.seriesNumber ? a.seriesNumber < b.seriesNumber : a.uid < b.uid;
    });
    return out;
}

std::string seriesList(const std::vector<DicomSeriesInfo>& series) {
    std::string s;
    for (std::size_t i = 0; i < series.size(); ++i) {
        const DicomSeriesInfo& x = series[i];
        s += format("%s%zu: %s (%s%s%s, %d files)", i ? "; " : "", i + 1, x.uid.empty() ? "(no UID)" : x.uid.c_str(),
                    x.modality.empty() ? "?" : x.modality.c_str(), x.description.empty() ? "" : " ",
                    x.description.c_str(), x.files);
    }
    return s;
}

std::string name(const std::string& file) { return fs::path(file).filename().string(); }

// The chosen series' geometry, checked; slices sorted along the normal.
Status checkSeries(std::vector<Slice>& s, const std::string& folder, Volume& geometry) {
    if (s.size() < 2)
        return Status::badInput(folder + ": the series has one slice: not a volume");
    const Slice& a = s.front();
    for (const Slice& x : s) {
        if (x.frames > 1)
            return Status::badInput(folder + ": " + name(x.file) + " is a multi-frame (enhanced) image; vrcm reads "
                                                                   "series of single-frame slices");
        if (x.samples != 1)
            return Status::badInput(folder + ": " + name(x.file) +
                                    format(": unsupported pixel type (%d samples per pixel, colour); vrcm reads "
                                           "greyscale volumes",
                                           x.samples));
        if (x.rows < 1 || x.columns < 1) return Status::badInput(folder + ": " + name(x.file) + " holds no image");
        if (!x.hasPosition || !x.hasOrientation || !x.hasSpacing)
            return Status::badInput(folder + ": " + name(x.file) +
                                    " lacks Image Position, Image Orientation or Pixel Spacing: not a volume slice");
        if (x.rows != a.rows || x.columns != a.columns)
            return Status::badInput(folder + format(": mixed series: slices of %dx%d and %dx%d pixels", a.columns,
                                                    a.rows, x.columns, x.rows));
        if ((x.row - a.row).cwiseAbs().maxCoeff() > 1e-4 || (x.column - a.column).cwiseAbs().maxCoeff() > 1e-4)
            return Status::badInput(folder + ": mixed series: slices of different orientation (" + name(a.file) +
                                    ", " + name(x.file) + ")");
        if (std::abs(x.rowSpacing - a.rowSpacing) > 1e-4 * a.rowSpacing ||
            std::abs(x.columnSpacing - a.columnSpacing) > 1e-4 * a.columnSpacing)
            return Status::badInput(folder + ": mixed series: slices of different pixel spacing (" + name(a.file) +
                                    ", " + name(x.file) + ")");
    }
    if (!(a.rowSpacing > 0) || !(a.columnSpacing > 0))
        return Status::badInput(folder + ": the pixel spacing is not positive");
    // Orthonormal in-plane axes (IOP is rounded in files) and the normal.
    if (a.row.norm() < 0.5 || a.column.norm() < 0.5)
        return Status::badInput(folder + ": the Image Orientation (Patient) is not a pair of unit vectors");
    const Vector3d u = a.row.normalized();
    const Vector3d w = (a.column - a.column.dot(u) * u);
    if (w.norm() < 0.5 || std::abs(a.row.normalized().dot(a.column.normalized())) > 1e-3)
        return Status::badInput(folder + ": the Image Orientation (Patient) axes are not perpendicular");
    const Vector3d v = w.normalized(), n = u.cross(v);
    for (Slice& x : s) x.s = x.position.dot(n);
    std::stable_sort(s.begin(), s.end(), [](const Slice& p, const Slice& q) {
        return p.s != q.s ? p.s < q.s : p.instance < q.instance;
    });
    std::vector<double> gaps;
    for (std::size_t i = 1; i < s.size(); ++i) {
        const double g = s[i].s - s[i - 1].s;
        if (g < 1e-3)
            return Status::badInput(folder + format(": two slices at the same position (%.3f mm along the normal: ",
                                                    s[i].s) +
                                    name(s[i - 1].file) + ", " + name(s[i].file) +
                                    "): mixed series (several acquisitions, echoes or phases)");
        gaps.push_back(g);
    }
    std::vector<double> sorted = gaps;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2), sorted.end());
    const double median = sorted[sorted.size() / 2];
    const double tol = std::max(1e-3, 0.01 * median);
    for (std::size_t i = 0; i < gaps.size(); ++i) {
        if (std::abs(gaps[i] - median) <= tol) continue;
        const double ratio = gaps[i] / median;
        const double m = std::round(ratio);
        if (m >= 2 && std::abs(ratio - m) < 0.05)
            return Status::badInput(folder + format(": missing slices: %d slice(s) missing between %.3f and %.3f mm "
                                                    "along the normal (slice spacing %.3f mm; after ",
                                                    static_cast<int>(m) - 1, s[i].s, s[i + 1].s, median) +
                                    name(s[i].file) + ")");
        const auto [lo, hi] = std::minmax_element(gaps.begin(), gaps.end());
        return Status::badInput(folder + format(": inconsistent slice spacing: gaps from %.3f to %.3f mm", *lo, *hi));
    }
    for (const Slice& x : s) {
        const Vector3d d = x.position - s.front().position;
        const Vector3d lateral = d - d.dot(n) * n;
        if (lateral.norm() > 0.01 + 1e-3 * d.norm())
            return Status::badInput(folder + format(": sheared series (the slices step %.2f deg off their normal, as "
                                                    "with a gantry tilt): vrcm reads orthogonal grids only",
                                                    radToDeg(std::atan2(lateral.norm(), std::abs(d.dot(n))))));
    }
    geometry.size = {a.columns, a.rows, static_cast<int>(s.size())};
    geometry.spacingMm = Vector3d(a.columnSpacing, a.rowSpacing, (s.back().s - s.front().s) / (s.size() - 1));
    geometry.directionLps.col(0) = u;
    geometry.directionLps.col(1) = v;
    geometry.directionLps.col(2) = n;
    geometry.originLps = s.front().position;
    return Status::success();
}

std::string ds(double v, int decimals) {
    // A DICOM decimal string: at most 16 characters.
    std::string t = fixed(v == 0.0 ? 0.0 : v, decimals);
    if (t.find('.') != std::string::npos) {
        while (!t.empty() && t.back() == '0') t.pop_back();
        if (!t.empty() && t.back() == '.') t.pop_back();
    }
    if (t == "-0") t = "0";
    if (t.size() > 16) t = significant(v, 10);
    return t;
}

}  // namespace

Result<std::vector<DicomSeriesInfo>> listDicomSeries(const std::string& folder) {
    images::silenceToolkits();
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) return Error{ErrorKind::Io, "cannot read '" + folder + "': not a folder"};
    const Result<std::vector<Slice>> slices = scanFolder(folder);
    if (!slices) return slices.error();
    return groupSeries(*slices);
}

namespace images {

Result<Volume> readDicom(const std::string& path, const std::string& series) {
    std::string folder = path, chosen = series;
    std::error_code ec;
    if (!fs::is_directory(path, ec)) {
        // One file stands for its series.
        folder = fs::path(path).parent_path().string();
        if (folder.empty()) folder = ".";
        gdcm::Scanner one;
        one.AddTag(kSeriesUid);
        if (!one.Scan(gdcm::Directory::FilenamesType{path}) || !one.IsKey(path.c_str()))
            return Error{ErrorKind::BadInput, path + ": not a DICOM file"};
        const std::string uid = trim(one.GetValue(path.c_str(), kSeriesUid));
        if (!chosen.empty() && chosen != uid)
            return Error{ErrorKind::BadInput, path + ": the file belongs to series " + uid + ", not " + chosen};
        chosen = uid;
    }
    const Result<std::vector<Slice>> scanned = scanFolder(folder);
    if (!scanned) return scanned.error();
    const std::vector<DicomSeriesInfo> list = groupSeries(*scanned);
    const DicomSeriesInfo* pick = nullptr;
    if (chosen.empty()) {
        if (list.size() > 1)
            return Error{ErrorKind::BadInput, folder + format(": %zu series in the folder; choose one by its UID or "
                                                              "number: ",
                                                              list.size()) +
                                                  seriesList(list)};
        pick = &list.front();
    } else {
        for (const DicomSeriesInfo& x : list)
            if (x.uid == chosen) pick = &x;
        double index = 0.0;
        if (!pick && parseNumber(chosen, index) && index >= 1 && index <= static_cast<double>(list.size()) &&
            index == std::floor(index))
            pick = &list[static_cast<std::size_t>(index) - 1];
        if (!pick)
            return Error{ErrorKind::BadInput, folder + ": no series '" + chosen + "' in the folder: " + seriesList(list)};
    }
    std::vector<Slice> slices;
    for (const Slice& s : *scanned)
        if (s.seriesUid == pick->uid) slices.push_back(s);
    Volume v;
    if (const Status s = checkSeries(slices, folder, v); !s) return s.error();

    std::vector<std::string> files;
    for (const Slice& s : slices) files.push_back(s.file);
    try {
        auto io = itk::GDCMImageIO::New();
        auto reader = itk::ImageSeriesReader<FloatImage>::New();
        reader->SetImageIO(io);
        reader->SetFileNames(files);
        reader->Update();
        const FloatImage& image = *reader->GetOutput();
        const Volume read = toVolume(image);
        if (read.size != v.size)
            return Error{ErrorKind::BadInput, folder + format(": the pixel data is %dx%dx%d, the headers say %dx%dx%d",
                                                              read.size[0], read.size[1], read.size[2], v.size[0],
                                                              v.size[1], v.size[2])};
        if ((read.originLps - v.originLps).norm() > 1e-3 ||
            (read.directionLps.leftCols<2>() - v.directionLps.leftCols<2>()).cwiseAbs().maxCoeff() > 1e-3)
            return Error{ErrorKind::BadInput, folder + ": ITK and the slice headers disagree on the geometry"};
        v.voxels = read.voxels;
        v.source.storedType = pixelTypeOf(io->GetComponentType());
    } catch (const itk::ExceptionObject& e) {
        return Error{ErrorKind::BadInput, folder + ": cannot read the DICOM series: " + describe(e)};
    } catch (const std::bad_alloc&) {
        return Error{ErrorKind::BadInput, folder + ": not enough memory for the volume"};
    }
    v.source.path = path;
    v.source.format = "DICOM";
    v.source.seriesUid = pick->uid;
    v.source.description = pick->description;
    v.source.modality = pick->modality;
    if (const Status s = v.validate(); !s) return Error{ErrorKind::BadInput, folder + ": " + s.message()};
    return v;
}

}  // namespace images

Status writeDicomSeries(const Volume& v, const std::string& folder, const DicomSeriesWriteOptions& o) {
    images::silenceToolkits();
    if (const Status s = v.validate(); !s) return Status::badInput(folder + ": " + s.message());
    if (o.studyUid.empty() || o.seriesUid.empty() || o.frameOfReferenceUid.empty() || o.instanceUidRoot.empty())
        return Status::badInput(folder + ": the study, series, frame of reference and instance UIDs are required");
    if (v.directionLps.determinant() < 0)
        return Status::badInput(folder + ": a left-handed grid cannot be written as DICOM slices along their normal");
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec || !fs::is_directory(folder, ec)) return Status::failure(ErrorKind::Io, "cannot create '" + folder + "'");
    if (!fs::is_empty(folder, ec)) return Status::badInput(folder + ": the folder is not empty");

    using Slice2 = itk::Image<short, 2>;
    const Vector3d u = v.directionLps.col(0), w = v.directionLps.col(1), n = v.directionLps.col(2);
    const std::string iop = ds(u.x(), 10) + "\\" + ds(u.y(), 10) + "\\" + ds(u.z(), 10) + "\\" + ds(w.x(), 10) + "\\" +
                            ds(w.y(), 10) + "\\" + ds(w.z(), 10);
    try {
        for (int k = 0; k < v.size[2]; ++k) {
            Slice2::Pointer slice = Slice2::New();
            Slice2::SizeType size;
            size[0] = static_cast<itk::SizeValueType>(v.size[0]);
            size[1] = static_cast<itk::SizeValueType>(v.size[1]);
            slice->SetRegions(Slice2::RegionType(size));
            Slice2::SpacingType spacing;
            spacing[0] = v.spacingMm[0];
            spacing[1] = v.spacingMm[1];
            slice->SetSpacing(spacing);
            slice->Allocate();
            short* out = slice->GetBufferPointer();
            const std::size_t plane = static_cast<std::size_t>(v.size[0]) * static_cast<std::size_t>(v.size[1]);
            const float* in = v.voxels.data() + plane * static_cast<std::size_t>(k);
            for (std::size_t i = 0; i < plane; ++i)
                out[i] = static_cast<short>(std::clamp(std::nearbyint(static_cast<double>(in[i])), -32768.0, 32767.0));

            const Vector3d p = v.originLps + k * v.spacingMm[2] * n;
            auto io = itk::GDCMImageIO::New();
            io->KeepOriginalUIDOn();
            itk::MetaDataDictionary d;
            auto put = [&d](const char* tag, const std::string& value) {
                itk::EncapsulateMetaData<std::string>(d, tag, value);
            };
            put("0008|0016", "1.2.840.10008.5.1.4.1.1.2");  // CT Image Storage
            put("0008|0018", o.instanceUidRoot + "." + std::to_string(k + 1));
            put("0008|0020", o.studyDate);
            put("0008|0030", o.studyTime);
            put("0008|0060", "CT");
            put("0008|1030", o.studyDescription);
            put("0008|103e", o.seriesDescription);
            put("0010|0010", o.patientName);
            put("0010|0020", o.patientId);
            put("0018|0050", ds(v.spacingMm[2], 6));
            put("0018|0088", ds(v.spacingMm[2], 6));
            put("0020|000d", o.studyUid);
            put("0020|000e", o.seriesUid);
            put("0020|0010", "1");
            put("0020|0011", std::to_string(o.seriesNumber));
            put("0020|0013", std::to_string(k + 1));
            put("0020|0032", ds(p.x(), 6) + "\\" + ds(p.y(), 6) + "\\" + ds(p.z(), 6));
            put("0020|0037", iop);
            put("0020|0052", o.frameOfReferenceUid);
            put("0020|1041", ds(p.dot(n), 6));
            put("0028|1050", ds(o.windowCenter, 3));
            put("0028|1051", ds(o.windowWidth, 3));
            put("0028|1052", "0");
            put("0028|1053", "1");
            put("0028|1054", "HU");
            // The writer hands the image's dictionary to the IO.
            slice->SetMetaDataDictionary(d);
            auto writer = itk::ImageFileWriter<Slice2>::New();
            writer->SetImageIO(io);
            writer->SetInput(slice);
            writer->SetFileName((fs::path(folder) / format("IM%04d.dcm", k + 1)).string());
            writer->Update();
        }
    } catch (const itk::ExceptionObject& e) {
        return Status::failure(ErrorKind::Io, "cannot write the DICOM series into '" + folder + "': " + images::describe(e));
    }
    return Status::success();
}

}  // namespace vrcm
