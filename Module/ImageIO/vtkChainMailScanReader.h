/**
 * @class   vtkChainMailScanReader
 * @brief   read a CT or MR scan (NRRD, MetaImage, NIfTI, DICOM series) with ITK
 *
 * FileName is a .nrrd/.nhdr, .mha/.mhd or .nii/.nii.gz file, or a directory holding a DICOM
 * series. The output vtkImageData keeps the scan's dimensions, spacing, origin, direction
 * matrix and voxel type (any scalar type ITK reads); its scalars are named "Scalars". A 2D
 * image becomes one slice. Vector images, and 4D images with more than one volume, are
 * errors.
 *
 * A directory with several series needs SeriesIdentifier (a series identifier as
 * GetSeries() lists it, or a prefix of one such as the SeriesInstanceUID) or SeriesIndex.
 *
 * An image larger than MaximumBytes (physical memory when 0) is refused before anything is
 * allocated. Every failure leaves an empty output, reports with vtkErrorMacro and keeps the
 * reason in GetLastError().
 */

#ifndef vtkChainMailScanReader_h
#define vtkChainMailScanReader_h

#include "ChainMailImageIOModule.h" // For export macro
#include "vtkImageAlgorithm.h"
#include "vtkNew.h" // For vtkNew

#include <string> // For std::string
#include <vector> // For std::vector

class vtkImageData;

class CHAINMAILIMAGEIO_EXPORT vtkChainMailScanReader : public vtkImageAlgorithm
{
public:
  static vtkChainMailScanReader* New();
  vtkTypeMacro(vtkChainMailScanReader, vtkImageAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /** The scan: a file, or a directory of DICOM files. */
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /** Which DICOM series of the directory to read: by identifier (or prefix), else by index. */
  vtkSetStringMacro(SeriesIdentifier);
  vtkGetStringMacro(SeriesIdentifier);
  vtkSetMacro(SeriesIndex, int);
  vtkGetMacro(SeriesIndex, int);
  ///@}

  ///@{
  /** Largest image accepted, in bytes; 0 means the machine's physical memory. */
  vtkSetClampMacro(MaximumBytes, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MaximumBytes, double);
  ///@}

  /** One DICOM series of a directory. */
  struct SeriesInfo
  {
    std::string Identifier;
    std::string Description;
    std::string Modality;
    std::size_t Files = 0;
  };

  /**
   * The DICOM series of FileName (a directory); false, with GetLastError(), when it holds
   * none. Reads only headers.
   */
  bool GetSeries(std::vector<SeriesInfo>& series);

  /**
   * The file format a name's extension stands for: "NRRD" (.nrrd, .nhdr), "MetaImage" (.mha,
   * .mhd), "NIfTI" (.nii, .nii.gz), or empty for anything else. Also what the writer uses.
   */
  static std::string GetFileFormat(const std::string& fileName);

  /**
   * The other files a scan at `path` is read from: the data files a MetaImage or NRRD header
   * names (one, a LIST or a pattern), or the regular files of a DICOM folder. A writer must not
   * replace them (a `.mhd` output brings its `.raw`). Empty when the data is in the file.
   */
  static std::vector<std::string> GetDataFiles(const std::string& path);

  /** "NRRD", "MetaImage", "NIfTI" or "DICOM" after a successful update. */
  const std::string& GetFormat() const { return this->Format; }

  /** The DICOM series read (empty for files). */
  const std::string& GetSeriesRead() const { return this->SeriesRead; }

  /** Why the last update failed; empty when it succeeded. */
  const std::string& GetLastError() const { return this->LastError; }

  /** What the last read or GetSeries() skipped (unreadable DICOM folder entries), one line each. */
  const std::vector<std::string>& GetWarnings() const { return this->Warnings; }

protected:
  vtkChainMailScanReader();
  ~vtkChainMailScanReader() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  bool Read();

  char* FileName = nullptr;
  char* SeriesIdentifier = nullptr;
  int SeriesIndex = -1;
  double MaximumBytes = 0.0;

  // The whole scan, read once per change of the parameters; outputs share its arrays.
  vtkNew<vtkImageData> Scan;
  vtkTimeStamp ReadTime;
  bool ReadOk = false;
  std::string Format;
  std::string SeriesRead;
  std::string LastError;
  std::vector<std::string> Warnings;

private:
  vtkChainMailScanReader(const vtkChainMailScanReader&) = delete;
  void operator=(const vtkChainMailScanReader&) = delete;
};

#endif
