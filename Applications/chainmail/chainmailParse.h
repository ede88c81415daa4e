// Text parsing for the chainmail tool: option values. Kept free of VTK so the rules are easy
// to read and to test. MOVES files: vtkChainMailMoveList, the parser the viewer shares.

#ifndef chainmailParse_h
#define chainmailParse_h

#include <stdexcept>
#include <string>
#include <vector>

namespace chainmail
{
// A user-facing error: main() prints "chainmail: <what()>" as one line and exits 1.
class Failure : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

// Which limit an option sets; decides the valid range.
enum class LimitKind
{
  Compression, // (0, 1]
  Stretch,     // >= 1
  Shear        // >= 0
};

// Parse "v" or "vi,vj,vk" given to `option` into three values; throws Failure naming the
// option and the value for anything else or for a value out of range.
void ParseLimit(const std::string& option, const std::string& text, LimitKind kind, double out[3]);

// Parse exactly as many comma-separated finite numbers as `layout` names ("cx,cy,cz,r"):
// the message names the option, its value and the wrong piece by its layout name.
void ParseNumbers(
  const std::string& option, const std::string& text, const std::string& layout, double* out);

// --walls "xmin,xmax,ymin,ymax,zmin,zmax", min <= max on every axis.
void ParseWalls(const std::string& text, double bounds[6]);

struct Sphere
{
  double Center[3];
  double Radius; // > 0
};
// --sphere "cx,cy,cz,r".
Sphere ParseSphere(const std::string& text);

struct Plane
{
  double Origin[3];
  double Normal[3]; // unit length
};
// --plane "ox,oy,oz,nx,ny,nz": the normal must not be zero; it comes back normalised.
Plane ParsePlane(const std::string& text);

// A sweep count for `option` (--relax, --release-relax): an integer >= 0.
int ParseSweeps(const std::string& option, const std::string& text);

// One-line, bounded rendering of untrusted text for a message.
std::string Quote(const std::string& text);

// A message as the one line the tool prints: line breaks and tabs become single spaces,
// control bytes are escaped. Formatting only: library decoration (ITK's "ITK ERROR: X(0x..):",
// VTK's file and line) is removed where the message enters (vtkChainMailScanITK's Describe,
// TakeVTKError), never scraped here.
std::string OneLine(std::string text);
}

#endif
