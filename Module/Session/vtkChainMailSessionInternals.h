// Private to ChainMail::Session: the session's object and state, the tasks' inputs and
// results, and the file helpers they share.
#ifndef vtkChainMailSessionInternals_h
#define vtkChainMailSessionInternals_h

#include "vtkChainMailSession.h"
#include "vtkChainMailSessionTask.h"
#include "vtkChainMailUndoHistory.h"

#include "vtkChainMailDeformedImage.h"
#include "vtkChainMailFilter.h"
#include "vtkChainMailRecentFiles.h"
#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkImplicitFunction.h"
#include "vtkLookupTable.h"
#include "vtkNew.h"
#include "vtkSmartPointer.h"
#include "vtkStructuredGrid.h"
#include "vtkUnsignedCharArray.h"

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

namespace chainmail
{
namespace session
{
// One-line, bounded rendering of untrusted text for a message.
std::string Quote(const std::string& text);
// Read a whole file; `role` names it in messages ("moves file", "session file").
bool ReadTextFile(
  const std::string& path, const std::string& role, std::string& text, std::string& why);
// Write whole or not at all (vtkChainMailOutputFile::WriteText).
bool WriteFileAtomically(const std::string& path, const std::string& bytes, std::string& why);
// Whether two paths name the same existing file (or the same path when one is missing).
bool SamePath(const std::string& a, const std::string& b);

std::string Base64Encode(const std::string& bytes);
bool Base64Decode(const std::string& text, std::string& bytes);
bool Compress(const std::string& bytes, std::string& out);
bool Decompress(const std::string& bytes, size_t size, std::string& out);

// FNV-1a 64 of an image's voxels (scalar type, dimensions and bytes): what "the scan
// changed" means for a session file.
std::string ImageChecksum(vtkImageData* image);
std::string ArrayChecksum(vtkDataArray* array);

using Obstacle = vtkChainMailSession::Obstacle;
// The obstacle list's JSON form: [{"type": "sphere", "center": [..], "radius": r},
// {"type": "plane", "origin": [..], "normal": [..]}].
std::string ObstaclesToJSON(const std::vector<Obstacle>& obstacles);
bool ObstaclesFromJSON(const std::string& text, std::vector<Obstacle>& obstacles, std::string& why);
// Check an obstacle's numbers (finite, radius > 0, normal non-zero; normalises it).
bool ValidObstacle(Obstacle& o, std::string& why);
vtkSmartPointer<vtkImplicitFunction> MakeObstacleFunction(const Obstacle& o);

// Everything a session file holds. The deformation state is kept as the XOR of its bits
// with the rest points' bits (StateXor, raw bytes of StateType), so that it can be decoded
// once the rest grid is built again.
struct SessionFileData
{
  std::string ScanPath, Series, ScanChecksum;
  std::string LabelsSource, LabelsPath, LabelsChecksum;
  vtkChainMailSession::SegmentationSettings Segmentation;
  vtkChainMailSession::BuildSettings Build;
  std::string TissuesJSON;
  std::string TissueTablePath;
  std::vector<Obstacle> Obstacles;
  bool HasObject = false;
  int Dimensions[3] = { 0, 0, 0 };
  std::string RestChecksum;
  std::vector<vtkIdType> Pins;
  bool RelaxationPlaying = false;
  int RelaxationSweepsPerStep = 4;
  double RelaxationTolerance = 1e-6;
  int StateType = 0; // VTK_FLOAT or VTK_DOUBLE
  std::string StateXor;
  std::deque<vtkChainMailUndoHistory::Record> Undo, Redo;
};
// Encode (the heavy part: compression) and parse the JSON text of a session file.
// FormatSessionFile reads `state` and `rest` (same type and size) for StateXor.
bool FormatSessionFile(SessionFileData& data, vtkDataArray* state, vtkDataArray* rest,
  std::string& text, std::string& why);
bool ParseSessionFile(const std::string& text, SessionFileData& data, std::string& why);
// The state that StateXor encodes, over `rest`; false when type or size do not match.
bool DecodeState(const SessionFileData& data, vtkDataArray* rest,
  vtkSmartPointer<vtkDataArray>& state, std::string& why);

// A tissue table with the same tissues (no pipeline state to copy).
vtkSmartPointer<vtkChainMailTissueTable> CopyTable(vtkChainMailTissueTable* table);

// The label map on the scan's grid (the deformation is in the scan's world space), sharing
// its voxels; nullptr unless both exist with the same dimensions.
vtkSmartPointer<vtkImageData> LabelsOnScanGrid(vtkImageData* labels, vtkImageData* scan);
}
}

//------------------------------------------------------------------------------
class vtkChainMailSession::vtkInternals
{
public:
  vtkSmartPointer<vtkImageData> Scan;
  vtkSmartPointer<vtkImageData> Labels;
  std::string ScanChecksum;
  std::string LabelsChecksum;
  std::string ScanFormat;
  vtkSmartPointer<vtkChainMailTissueTable> Tissues;
  vtkNew<vtkLookupTable> Lookup;

  // The object; all null when none.
  vtkSmartPointer<vtkStructuredGrid> Rest;
  vtkSmartPointer<vtkChainMailFilter> Filter;
  vtkSmartPointer<vtkChainMailDeformedImage> Deformed;
  // The labels the deformed image deforms with the scan (its input 2; compared by address).
  vtkImageData* DeformedLabelsOf = nullptr;
  vtkSmartPointer<vtkUnsignedCharArray> Pins;
  std::vector<vtkSmartPointer<vtkImplicitFunction>> ObstacleFunctions;
  // The build settings, labels and tissues the object was built with (for session files).
  BuildSettings BuiltWith;
  // The state at the end of the last recorded action, in the points' precision: the undo
  // record of the next action is the difference from it.
  vtkSmartPointer<vtkDataArray> Shadow;
  bool RelaxPending = false; // relaxation since the last record
  int CoalesceObstacle = -1; // the obstacle the newest record moved, while nothing else happened

  vtkNew<vtkChainMailUndoHistory> History;
  vtkNew<vtkChainMailRecentFiles> Recent;

  // Bumped when the scan, labels or object are replaced: tasks made before are stale.
  uint64_t ScanGeneration = 1;
  uint64_t LabelsGeneration = 1;
  uint64_t ObjectGeneration = 1;
};

//------------------------------------------------------------------------------
class vtkChainMailSessionTask::vtkInternals
{
public:
  const void* Owner = nullptr; // the session that made the task
  uint64_t ScanGeneration = 0;
  uint64_t LabelsGeneration = 0;
  uint64_t ObjectGeneration = 0;
  vtkMTimeType TissuesTime = 0; // the session table's MTime when the task was made
  bool Overwrite = false;

  // Inputs.
  std::string Series;
  vtkSmartPointer<vtkImageData> Scan;
  vtkSmartPointer<vtkImageData> Labels;
  std::string ScanChecksum;
  vtkChainMailSession::SegmentationSettings Segmentation;
  vtkChainMailSession::BuildSettings Build;
  vtkSmartPointer<vtkChainMailTissueTable> Tissues; // a copy
  std::vector<vtkChainMailSession::Obstacle> Obstacles;
  vtkSmartPointer<vtkStructuredGrid> Deformed; // a copy of the deformed grid (saves)
  vtkSmartPointer<vtkDataArray> State;         // a copy of the state (session saves)
  vtkSmartPointer<vtkDataArray> RestPoints;    // the rest points (immutable)
  chainmail::session::SessionFileData File;    // SAVE_SESSION input, OPEN_SESSION result

  // Results.
  vtkSmartPointer<vtkImageData> Image; // the scan or labels read or segmented
  std::string Checksum;
  std::string Format;
  std::string SeriesRead;
  vtkSmartPointer<vtkStructuredGrid> Rest;
  vtkSmartPointer<vtkChainMailFilter> Filter;
  vtkSmartPointer<vtkChainMailDeformedImage> DeformedImage;
  std::vector<vtkChainMailSession::Obstacle> KeptObstacles;
  std::vector<vtkSmartPointer<vtkImplicitFunction>> ObstacleFunctions;
  vtkSmartPointer<vtkUnsignedCharArray> Pins;
  vtkSmartPointer<vtkDataArray> Shadow;
  std::string Warning;
  // OPEN_SESSION: the scan and labels read (Image is unused then).
  vtkSmartPointer<vtkImageData> OpenedScan, OpenedLabels;
  std::string OpenedScanFormat;
};

#endif
