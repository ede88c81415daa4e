// Checks of scan files that ITK does not make, or makes by printing a warning and going on:
// header fields (spacing, directions, data files), geometry, and whether the voxel data the
// header promises is there and decodes. Private to ChainMail::ImageIO; no ITK here, so the
// fuzzers can drive it alone.

#ifndef vtkChainMailScanChecks_h
#define vtkChainMailScanChecks_h

#include <string> // For std::string
#include <vector> // For std::vector

namespace vtkChainMailScanChecks
{
/**
 * Before ITK opens `path` (format "NRRD", "MetaImage" or "NIfTI"): every data file the
 * header names exists and is a regular file (a FIFO would block the reader), the spacing,
 * origin and direction fields are finite numbers (spacing > 0), and a NIfTI header has a
 * valid size, a single-file magic, vox_offset after the header, bitpix matching datatype,
 * finite scl_slope / scl_inter and non-zero pixdim. False with `error` naming the field.
 */
bool CheckHeader(const std::string& path, const std::string& format, std::string& error);

/**
 * The geometry ITK reports, for `axes` (2 or 3) axes: spacing finite in [1e-6, 1e6], origin
 * finite, direction finite and not singular. False with `error` naming the field.
 */
bool CheckGeometry(
  const double spacing[3], const double origin[3], const double direction[9], std::string& error);

/**
 * MetaImage voxel data: all `bytes` are there (LOCAL, one data file or a LIST of them), and
 * compressed data decodes to exactly `bytes`. False with `error` set.
 */
bool CheckMetaImageData(const std::string& path, double bytes, std::string& error);

/**
 * A compressed stream of `available` bytes cannot expand to more than about 1032 times its
 * size (zlib's limit): refuse a header that claims more, before anything is allocated.
 */
bool CheckCompressionRatio(double needed, double available, std::string& error);

/**
 * NRRD voxel data: a gzip block decodes whole (CRC included) to at least `bytes`, and
 * every ascii value fits the header's type. False with `error` set.
 */
bool CheckNrrdData(const std::string& path, double bytes, std::string& error);

/**
 * NIfTI voxel data: the `voxels` of bitpix bits each are there after vox_offset, and a
 * gzip file decompresses without error. False with `error` set.
 */
bool CheckNiftiData(const std::string& path, double voxels, std::string& error);

/**
 * A DICOM Part-10 file walked element by element, without GDCM (which asserts on a data set
 * cut short): every element and sequence lies inside the file, uncompressed pixel data holds
 * Rows x Columns x SamplesPerPixel x NumberOfFrames x BitsAllocated / 8 bytes, and
 * PixelSpacing (0028,0030) holds two positive numbers. True also for files this check does
 * not judge (no "DICM" at byte 128, big-endian or deflated data sets). False with `error`.
 */
bool CheckDicomFile(const std::string& path, std::string& error);

/** "1.5 GiB" */
std::string FormatBytes(double bytes);

/** The files a MetaImage or NRRD header names for its data (empty for data in the file). */
std::vector<std::string> DataFiles(const std::string& path, const std::string& format);
}

#endif
