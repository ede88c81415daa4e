// The ITK side of ChainMail::ImageIO, behind an interface of VTK types only, so that the
// module's public headers (and everything that includes them) never see ITK.

#ifndef vtkChainMailScanITK_h
#define vtkChainMailScanITK_h

#include "vtkType.h" // For vtkIdType

#include <string> // For std::string
#include <vector> // For std::vector

class vtkImageData;

namespace vtkChainMailScanITK
{
/** One DICOM series found in a directory. */
struct Series
{
  std::string Identifier;  // ITK's series identifier (SeriesInstanceUID plus details)
  std::string Description; // SeriesDescription (0008|103e), may be empty
  std::string Modality;    // 0008|0060, may be empty
  std::size_t Files = 0;
};

/** File formats by extension: "NRRD", "MetaImage", "NIfTI", or empty when unsupported. */
std::string FormatOfPath(const std::string& path);

/** Bytes of physical memory, the default ceiling for one image or grid. */
double PhysicalMemoryBytes();

/** "1.5 GiB" */
std::string FormatBytes(double bytes);

/**
 * Read a NRRD, MetaImage or NIfTI file into `image` (dimensions, spacing, origin, direction
 * and voxel type kept; one scalar component, 2D images as one slice). Refuses, before
 * allocating, an image of more than `maxBytes`. False with `error` set on failure.
 */
bool ReadFile(const std::string& path, double maxBytes, vtkImageData* image, std::string& error);

/**
 * The DICOM series in `directory`, in ITK's order. False with `error` when none. Entries that
 * cannot be read (dangling links, loops, FIFOs) are skipped, each with a line in `warnings`.
 */
bool ListSeries(const std::string& directory, std::vector<Series>& series, std::string& error,
  std::vector<std::string>* warnings = nullptr);

/**
 * Read one DICOM series of `directory`: the one whose identifier is or starts with `uid`
 * when `uid` is not empty, else the `index`-th (index < 0: the only one). Duplicate slice
 * positions, missing slices and uneven spacing are refused.
 */
bool ReadSeries(const std::string& directory, const std::string& uid, int index, double maxBytes,
  vtkImageData* image, std::string& seriesIdentifier, std::string& error,
  std::vector<std::string>* warnings = nullptr);

// The writers take an image whose point scalars have one component (the caller checks).

/**
 * Write `image`'s scalars to a NRRD, MetaImage or NIfTI file (format from the extension), in
 * place: the caller stages it (vtkChainMailOutputFile).
 */
bool WriteFile(vtkImageData* image, const std::string& path, bool compress, std::string& error);

/**
 * Write `image` as a DICOM series into the existing `directory` (the caller's staging
 * folder), one file per slice named <prefix>0001.dcm, ...; 8- and 16-bit integer voxels only.
 */
bool WriteSeries(vtkImageData* image, const std::string& directory, const std::string& prefix,
  const std::string& modality, const std::string& description, std::string& error);
}

#endif
