#pragma once
// Private to vrcm_images (included by VolumeFiles.cpp and DicomSeries.cpp only): the ITK side
// of the Volume interface. Never include this from a public header.
#include <string>

#include <itkMacro.h>
#include <itkImage.h>
#include <itkImageIOBase.h>

#include "control/core/Error.h"
#include "control/image/Volume.h"

namespace vrcm::images {

using FloatImage = itk::Image<float, 3>;

// One line from an ITK exception (its descriptions run over several lines).
std::string describe(const itk::ExceptionObject& e);

PixelType pixelTypeOf(itk::IOComponentEnum c);

// A refusal for what the image IO says the file holds, or success for a 3-D scalar volume
// (extra dimensions of size 1 are allowed, e.g. a NIfTI with dim[4] == 1).
Status checkHeader(const itk::ImageIOBase& io, const std::string& path);

// The voxels and geometry of an ITK image as a Volume (ITK's physical space is LPS).
Volume toVolume(const FloatImage& image);

// A DICOM folder, or one .dcm file standing for its series (DicomSeries.cpp).
Result<Volume> readDicom(const std::string& path, const std::string& series);

// Turns off ITK's and GDCM's own printing to stderr (the station reports one line itself).
void silenceToolkits();

}  // namespace vrcm::images
