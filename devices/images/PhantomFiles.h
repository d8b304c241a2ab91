#pragma once
// The phantom as files (what `vrcm phantom` writes and the planner can open), all in one folder:
//   phantom.nrrd               the CT volume, gzip-compressed NRRD (int16 HU, LPS geometry)
//   phantom.nii.gz             the same volume as NIfTI (ITK writes its qform/sform in RAS)
//   dicom/IM0001.dcm ...       the same volume as a CT DICOM series (one file per slice)
//   fiducials.mrk.json         the fiducial centres, image RAS (written LPS, as Slicer writes)
//   plan.mrk.json              the suggested plan: a Line, entry then target, image RAS
//   tracker-fiducials.mrk.json the fiducials as a tracked pointer touched them (tracker frame,
//                              touch error of the given RMS), to try `vrcm register` on
//   ImageToTracker.tfm         the true placement (Slicer's form: see ItkTransformFile.h)
//   phantom.json               the design: geometry, HU values, true positions in both frames
// The folder is written beside the target under a temporary name and renamed into place only
// when every file is complete; an existing folder is replaced only when it holds a previous
// phantom (its phantom.json), an empty one is filled, any other is refused. Every DICOM UID is
// derived from the design (2.25.<128-bit hash>), so the same inputs give the same bytes.
#include <string>

#include "control/core/Error.h"
#include "control/image/Volume.h"
#include "devices/phantom/Phantom.h"

namespace vrcm {

struct PhantomFileNames {
    std::string nrrd = "phantom.nrrd", nifti = "phantom.nii.gz", dicom = "dicom";
    std::string fiducials = "fiducials.mrk.json", plan = "plan.mrk.json";
    std::string trackerFiducials = "tracker-fiducials.mrk.json";
    std::string imageToTracker = "ImageToTracker.tfm", manifest = "phantom.json";
};

// The manifest (phantom.json) text: one JSON object.
std::string phantomManifestJson(const PhantomDesign& design, double touchErrorRmsMm);

Status writePhantomFiles(const PhantomDesign& design, const Volume& volume, const std::string& folder,
                         double touchErrorRmsMm);

}  // namespace vrcm
