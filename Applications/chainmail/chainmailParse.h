// Text parsing for the chainmail tool: link limits and moves files. Kept free of VTK so the
// rules are easy to read and to test.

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

struct Move
{
  int Index[3];
  double Target[3];
  int Line; // 1-based line of the moves file, for error messages
};

// Read "i j k x y z" lines; blank and '#' lines are skipped. `name` is the path as the user
// gave it, used in messages ("name:line: ...").
std::vector<Move> ReadMoves(const std::string& name);

// One-line, bounded rendering of untrusted text for a message.
std::string Quote(const std::string& text);
}

#endif
