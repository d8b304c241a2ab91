// NRRD, NIfTI and MetaImage through ITK's own image IOs, chosen explicitly by the file name
// (no IO factory: what reads what is stated here), and the shared ITK-to-Volume helpers.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>
#include <system_error>

#include <itkImageFileReader.h>
#include <itkImageFileWriter.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

#include "control/core/Text.h"
#include "devices/images/ItkVolume.h"
#include "devices/images/VolumeIo.h"

namespace vrcm {

namespace images {

std::string describe(const itk::ExceptionObject& e) {
    std::string d = e.GetDescription() ? e.GetDescription() : "";
    // ITK descriptions often start with a newline and repeat the class: keep the first real line.
    std::string first;
    std::size_t at = 0;
    while (at <= d.size()) {
        const std::size_t nl = d.find('\n', at);
        std::string line = d.substr(at, nl == std::string::npos ? std::string::npos : nl - at);
        const std::size_t b = line.find_first_not_of(" \t\r");
        if (b != std::string::npos) {
            first = line.substr(b);
            break;
        }
        if (nl == std::string::npos) break;
        at = nl + 1;
    }
    return oneLine(first.empty() ? std::string("unknown ITK error") : first);
}

PixelType pixelTypeOf(itk::IOComponentEnum c) {
    switch (c) {
        case itk::IOComponentEnum::UCHAR: return PixelType::UInt8;
        case itk::IOComponentEnum::CHAR: return PixelType::Int8;
        case itk::IOComponentEnum::USHORT: return PixelType::UInt16;
        case itk::IOComponentEnum::SHORT: return PixelType::Int16;
        case itk::IOComponentEnum::UINT: return PixelType::UInt32;
        case itk::IOComponentEnum::INT: return PixelType::Int32;
        case itk::IOComponentEnum::ULONG:
        case itk::IOComponentEnum::ULONGLONG: return PixelType::UInt64;
        case itk::IOComponentEnum::LONG:
        case itk::IOComponentEnum::LONGLONG: return PixelType::Int64;
        case itk::IOComponentEnum::FLOAT: return PixelType::Float32;
        default: return PixelType::Float64;
    }
}

Status checkHeader(const itk::ImageIOBase& io, const std::string& path) {
    const unsigned nd = io.GetNumberOfDimensions();
    if (nd < 3) return Status::badInput(path + format(": a %u-D image, not a volume", nd));
    for (unsigned d = 3; d < nd; ++d)
        if (io.GetDimensions(d) != 1)
            return Status::badInput(path + format(": a %u-D image holding %zu volumes (a time series?): vrcm reads "
                                                  "one 3-D volume",
                                                  nd, static_cast<std::size_t>(io.GetDimensions(d))));
    const itk::IOComponentEnum c = io.GetComponentType();
    if (io.GetPixelType() != itk::IOPixelEnum::SCALAR || io.GetNumberOfComponents() != 1 ||
        c == itk::IOComponentEnum::UNKNOWNCOMPONENTTYPE || c == itk::IOComponentEnum::LDOUBLE)
        return Status::badInput(path + ": unsupported pixel type " +
                                itk::ImageIOBase::GetPixelTypeAsString(io.GetPixelType()) + " of " +
                                itk::ImageIOBase::GetComponentTypeAsString(c) +
                                format(" with %u component(s): vrcm reads scalar volumes (CT, MR)",
                                       io.GetNumberOfComponents()));
    double voxels = 1.0;
    for (unsigned d = 0; d < 3; ++d) {
        if (io.GetDimensions(d) < 1) return Status::badInput(path + ": the image has an empty axis");
        voxels *= static_cast<double>(io.GetDimensions(d));
    }
    if (voxels > 2.0e9) return Status::badInput(path + ": the volume is too large (more than 2e9 voxels)");
    return Status::success();
}

Volume toVolume(const FloatImage& image) {
    Volume v;
    const FloatImage::RegionType region = image.GetLargestPossibleRegion();
    for (int a = 0; a < 3; ++a) {
        v.size[static_cast<std::size_t>(a)] = static_cast<int>(region.GetSize()[static_cast<unsigned>(a)]);
        v.spacingMm[a] = image.GetSpacing()[static_cast<unsigned>(a)];
        v.originLps[a] = image.GetOrigin()[static_cast<unsigned>(a)];
        for (int b = 0; b < 3; ++b)
            v.directionLps(a, b) = image.GetDirection()[static_cast<unsigned>(a)][static_cast<unsigned>(b)];
    }
    const float* p = image.GetBufferPointer();
    v.voxels.assign(p, p + v.voxelCount());
    return v;
}

}  // namespace images

namespace {

namespace fs = std::filesystem;

std::string lowerName(const std::string& path) {
    std::string s = fs::path(path).filename().string();
    std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return s;
}

bool endsWith(const std::string& s, const std::string& suffix) {
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

struct FileFormat {
    const char* name = nullptr;  // nullptr: unknown
    itk::ImageIOBase::Pointer io;
};

FileFormat formatOf(const std::string& path) {
    const std::string n = lowerName(path);
    if (endsWith(n, ".nrrd") || endsWith(n, ".nhdr")) return {"NRRD", itk::NrrdImageIO::New().GetPointer()};
    if (endsWith(n, ".nii") || endsWith(n, ".nii.gz")) return {"NIfTI", itk::NiftiImageIO::New().GetPointer()};
    if (endsWith(n, ".mha") || endsWith(n, ".mhd")) return {"MetaImage", itk::MetaImageIO::New().GetPointer()};
    return {};
}

template <class T>
T storedValue(float v) {
    if constexpr (std::is_integral_v<T>) {
        const double r = std::nearbyint(static_cast<double>(v));
        const double lo = static_cast<double>(std::numeric_limits<T>::lowest());
        const double hi = static_cast<double>(std::numeric_limits<T>::max());
        return static_cast<T>(std::clamp(std::isfinite(r) ? r : 0.0, lo, hi));
    } else {
        return static_cast<T>(v);
    }
}

template <class T>
void writeAs(const Volume& v, const std::string& path, itk::ImageIOBase* io, bool compress) {
    using Image = itk::Image<T, 3>;
    typename Image::Pointer image = Image::New();
    typename Image::SizeType size;
    typename Image::SpacingType spacing;
    typename Image::PointType origin;
    typename Image::DirectionType direction;
    for (unsigned a = 0; a < 3; ++a) {
        size[a] = static_cast<itk::SizeValueType>(v.size[a]);
        spacing[a] = v.spacingMm[static_cast<int>(a)];
        origin[a] = v.originLps[static_cast<int>(a)];
        for (unsigned b = 0; b < 3; ++b) direction[a][b] = v.directionLps(static_cast<int>(a), static_cast<int>(b));
    }
    image->SetRegions(typename Image::RegionType(size));
    image->SetSpacing(spacing);
    image->SetOrigin(origin);
    image->SetDirection(direction);
    image->Allocate();
    T* out = image->GetBufferPointer();
    for (std::size_t i = 0; i < v.voxels.size(); ++i) out[i] = storedValue<T>(v.voxels[i]);
    typename itk::ImageFileWriter<Image>::Pointer writer = itk::ImageFileWriter<Image>::New();
    writer->SetImageIO(io);
    writer->SetFileName(path);
    writer->SetInput(image);
    writer->SetUseCompression(compress);
    writer->Update();
}

}  // namespace

Result<Volume> readVolume(const std::string& path, const VolumeReadOptions& options) {
    images::silenceToolkits();
    std::error_code ec;
    const fs::file_status st = fs::status(path, ec);
    if (ec || !fs::exists(st)) return Error{ErrorKind::Io, "cannot read '" + path + "': no such file or folder"};
    if (fs::is_directory(st) || endsWith(lowerName(path), ".dcm")) return images::readDicom(path, options.dicomSeries);
    FileFormat f = formatOf(path);
    if (!f.name)
        return Error{ErrorKind::BadInput, path + ": unknown volume format (NRRD .nrrd/.nhdr, NIfTI .nii/.nii.gz, "
                                                 "MetaImage .mha/.mhd, or a DICOM folder)"};
    try {
        f.io->SetFileName(path);
        if (!f.io->CanReadFile(path.c_str()))
            return Error{ErrorKind::BadInput, path + ": not a readable " + std::string(f.name) + " file"};
        f.io->ReadImageInformation();
        if (const Status s = images::checkHeader(*f.io, path); !s) return s.error();
        const PixelType stored = images::pixelTypeOf(f.io->GetComponentType());
        auto reader = itk::ImageFileReader<images::FloatImage>::New();
        reader->SetImageIO(f.io);
        reader->SetFileName(path);
        reader->Update();
        Volume v = images::toVolume(*reader->GetOutput());
        v.source.path = path;
        v.source.format = f.name;
        v.source.storedType = stored;
        if (const Status s = v.validate(); !s) return Error{ErrorKind::BadInput, path + ": " + s.message()};
        return v;
    } catch (const itk::ExceptionObject& e) {
        return Error{ErrorKind::BadInput, path + ": cannot read " + std::string(f.name) + ": " + images::describe(e)};
    } catch (const std::bad_alloc&) {
        return Error{ErrorKind::BadInput, path + ": not enough memory for the volume"};
    }
}

Status writeVolume(const Volume& v, const std::string& path, PixelType stored) {
    images::silenceToolkits();
    if (const Status s = v.validate(); !s) return Status::badInput(path + ": " + s.message());
    FileFormat f = formatOf(path);
    if (!f.name || endsWith(lowerName(path), ".nhdr") || endsWith(lowerName(path), ".mhd"))
        return Status::badInput(path + ": write a volume as .nrrd, .nii, .nii.gz or .mha");
    // The temporary file keeps the name's ending: ITK's NIfTI IO compresses by ".gz".
    const fs::path target(path);
    const fs::path tmp = target.parent_path() / (".partial-" + target.filename().string());
    const bool compress = std::string(f.name) != "NIfTI";  // NIfTI: by the name's .gz
    try {
        switch (stored) {
            case PixelType::UInt8: writeAs<unsigned char>(v, tmp.string(), f.io, compress); break;
            case PixelType::Int16: writeAs<short>(v, tmp.string(), f.io, compress); break;
            case PixelType::UInt16: writeAs<unsigned short>(v, tmp.string(), f.io, compress); break;
            case PixelType::Int32: writeAs<int>(v, tmp.string(), f.io, compress); break;
            case PixelType::Float32: writeAs<float>(v, tmp.string(), f.io, compress); break;
            default:
                return Status::badInput(path + ": writing " + std::string(toString(stored)) +
                                        " voxels is not supported (uint8, int16, uint16, int32 or float32)");
        }
    } catch (const itk::ExceptionObject& e) {
        std::error_code ec;
        fs::remove(tmp, ec);
        return Status::failure(ErrorKind::Io, "cannot write '" + path + "': " + images::describe(e));
    }
    std::error_code ec;
    fs::rename(tmp, target, ec);
    if (ec) {
        fs::remove(tmp, ec);
        return Status::failure(ErrorKind::Io, "cannot write '" + path + "'");
    }
    return Status::success();
}

}  // namespace vrcm
