#pragma once
// Reading and writing medical volumes: the only code of the station that sees ITK and GDCM
// (library vrcm_images; its two .cpp files hold every ITK and GDCM include, so nothing else pays
// their compile time). Everything crosses this interface as a plain Volume (control/image).
//
// Formats (docs/images.md says why ITK 5.2 and how each frame is handled):
//   NRRD       .nrrd, .nhdr (raw or gzip; "space" LPS or RAS, converted to LPS by ITK)
//   NIfTI      .nii, .nii.gz (qform/sform are RAS; ITK converts them to LPS)
//   MetaImage  .mha, .mhd (TransformMatrix and Offset are LPS, as ITK writes them)
//   DICOM      a folder holding one or more series (or one .dcm file: its series); slices are
//              sorted along the slice normal from Image Position/Orientation (Patient), LPS
// Refusals, each one message naming the file and nothing half-loaded: an unknown format, a file
// that cannot be read or is truncated, a 2-D image, a 4-D image with more than one volume, a
// non-scalar pixel type (RGB, vector, complex), a sheared or non-orthonormal grid; for DICOM
// also several series with none chosen (the message lists them), a mixed series (slices of
// different size, orientation or pixel spacing), duplicate slice positions, missing slices,
// inconsistent slice spacing, a gantry-tilted (sheared) series, multi-frame files.
#include <string>
#include <vector>

#include "control/core/Error.h"
#include "control/image/Volume.h"

namespace vrcm {

struct DicomSeriesInfo {
    std::string uid;          // Series Instance UID
    int seriesNumber = -1;    // -1 when the files carry none
    std::string description;  // Series Description
    std::string modality;
    int files = 0;
};

// The image series of a DICOM folder (searched recursively), in series-number order.
Result<std::vector<DicomSeriesInfo>> listDicomSeries(const std::string& folder);

struct VolumeReadOptions {
    // For a DICOM folder with several series: the Series Instance UID, or its number in
    // listDicomSeries order ("1", "2", ...). Empty: the folder must hold one series.
    std::string dicomSeries;
};

Result<Volume> readVolume(const std::string& path, const VolumeReadOptions& options = {});

// Writes v to `path` (format from the name: .nrrd gzip-compressed, .nii, .nii.gz, .mha), with
// voxels stored as `stored` (rounded and clamped to its range); atomically (a temporary file
// beside it, renamed when complete).
Status writeVolume(const Volume& v, const std::string& path, PixelType stored = PixelType::Int16);

struct DicomSeriesWriteOptions {
    std::string patientName = "VRCM^Phantom";
    std::string patientId = "VRCM-PHANTOM";
    std::string studyUid, seriesUid, frameOfReferenceUid;  // required
    std::string instanceUidRoot;  // slice k (0-based) gets instanceUidRoot + "." + (k + 1); required
    std::string studyDescription = "vrcm phantom";
    std::string seriesDescription = "vrcm phantom CT";
    std::string studyDate = "20000101";  // fixed: the same inputs give the same files
    std::string studyTime = "000000";
    int seriesNumber = 1;
    double windowCenter = 40.0, windowWidth = 400.0;
};

// One CT Image Storage file per slice (IM0001.dcm, ...), signed 16-bit values in HU (rescale
// slope 1, intercept 0), into `folder` (created if missing; must not already hold files).
Status writeDicomSeries(const Volume& v, const std::string& folder, const DicomSeriesWriteOptions& options);

}  // namespace vrcm
