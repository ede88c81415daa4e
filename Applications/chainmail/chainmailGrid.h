// VTK side of the chainmail tool: quiet VTK messages, read the input grid, write the output.

#ifndef chainmailGrid_h
#define chainmailGrid_h

#include "vtkSmartPointer.h"

#include <string>

class vtkStructuredGrid;

namespace chainmail
{
/**
 * Route VTK's errors and warnings (vtkOutputWindow and vtkLogger, which VTK 9 also prints
 * to stderr) into a buffer, so that the user sees only the tool's own one-line message.
 */
void CaptureVTKMessages();

// The text of the first VTK error since the last call (without VTK's file/line/object
// decoration), or an empty string when there was none. Clears the buffer.
std::string TakeVTKError();

// Throw Failure unless `path` has a supported extension (.vts, .vti) and is a readable,
// non-empty file.
void CheckGridFile(const std::string& path);

// Read a .vts or .vti file as a structured grid. Image voxels become elements at their world
// positions through vtkChainMailImageToGrid (grid axes along world +x, +y, +z, as for scans),
// point data carried over. Throws Failure with the reason.
vtkSmartPointer<vtkStructuredGrid> ReadGrid(const std::string& path);

// Write `grid` as a binary (appended, raw, LZ4-compressed) VTK XML structured grid. Throws
// Failure.
void WriteGrid(vtkStructuredGrid* grid, const std::string& path, const std::string& shownPath);
}

#endif
