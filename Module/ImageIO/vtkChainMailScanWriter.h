/**
 * @class   vtkChainMailScanWriter
 * @brief   write an image as NRRD, MetaImage, NIfTI or a DICOM series with ITK
 *
 * The format follows FileName's extension (.nrrd, .nhdr, .mha, .mhd, .nii, .nii.gz); with
 * DICOMSeries on, FileName is a directory (created when missing) that receives one file per
 * slice, <FilePrefix>0001.dcm ..., in a new series of its own (8- and 16-bit integer voxels).
 * Dimensions, spacing, origin and direction are written; the input's active point scalars
 * (one component) are the voxels.
 *
 * Files are written beside their destination under a temporary name and renamed into place
 * once complete, so a failed write never leaves a partial file. Failures report with
 * vtkErrorMacro and GetLastError().
 */

#ifndef vtkChainMailScanWriter_h
#define vtkChainMailScanWriter_h

#include "ChainMailImageIOModule.h" // For export macro
#include "vtkSmartPointer.h"        // For vtkSmartPointer
#include "vtkWriter.h"

#include <string> // For std::string
#include <vector> // For std::vector

class vtkChainMailOutputFile;
class vtkImageData;

class CHAINMAILIMAGEIO_EXPORT vtkChainMailScanWriter : public vtkWriter
{
public:
  static vtkChainMailScanWriter* New();
  vtkTypeMacro(vtkChainMailScanWriter, vtkWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  vtkImageData* GetInput();

  ///@{
  /** Destination file, or directory with DICOMSeries on. */
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /** Write a DICOM series into the directory FileName. */
  vtkSetMacro(DICOMSeries, bool);
  vtkGetMacro(DICOMSeries, bool);
  vtkBooleanMacro(DICOMSeries, bool);
  ///@}

  ///@{
  /** DICOM file names, modality (CT, MR) and series description. */
  vtkSetStringMacro(FilePrefix);
  vtkGetStringMacro(FilePrefix);
  vtkSetStringMacro(Modality);
  vtkGetStringMacro(Modality);
  vtkSetStringMacro(SeriesDescription);
  vtkGetStringMacro(SeriesDescription);
  ///@}

  ///@{
  /** Compress the voxels (gzip) where the format allows; .nii.gz always is. */
  vtkSetMacro(Compress, bool);
  vtkGetMacro(Compress, bool);
  vtkBooleanMacro(Compress, bool);
  ///@}

  /**
   * A file the output must not replace (an input of the run); compared by device and inode.
   * `role` names it in the message.
   */
  void AddProtectedPath(const std::string& path, const std::string& role = "input");

  /**
   * Write into this opened output's temporary path and leave the commit to the caller, which
   * commits it together with its other outputs (vtkChainMailOutputFile::CommitAll). Null (the
   * default): the writer stages and commits FileName itself.
   */
  void SetStagedOutput(vtkChainMailOutputFile* output);

  /** Why the last write failed; empty when it succeeded. */
  const std::string& GetLastError() const { return this->LastError; }

protected:
  vtkChainMailScanWriter();
  ~vtkChainMailScanWriter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  void WriteData() override;

  char* FileName = nullptr;
  bool DICOMSeries = false;
  char* FilePrefix = nullptr;
  char* Modality = nullptr;
  char* SeriesDescription = nullptr;
  bool Compress = false;
  std::string LastError;
  std::vector<std::pair<std::string, std::string>> ProtectedPaths;
  vtkSmartPointer<vtkChainMailOutputFile> StagedOutput;

private:
  vtkChainMailScanWriter(const vtkChainMailScanWriter&) = delete;
  void operator=(const vtkChainMailScanWriter&) = delete;
};

#endif
