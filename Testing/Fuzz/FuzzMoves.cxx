// libFuzzer: the moves-file parser. Any input gives moves or a chainmail::Failure, whose text
// is one line.
#include "chainmailParse.h"

#include <cmath>
#include <cstdlib>
#include <sstream>

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size)
{
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try
  {
    for (const chainmail::Move& m : chainmail::ParseMoves(in, "moves.txt"))
    {
      if (!std::isfinite(m.Target[0]) || !std::isfinite(m.Target[1]) ||
        !std::isfinite(m.Target[2]) || m.Line < 1)
      {
        std::abort(); // a move that passed the parser must be usable
      }
    }
  }
  catch (const chainmail::Failure& e)
  {
    if (std::string(e.what()).find('\n') != std::string::npos)
    {
      std::abort();
    }
  }
  return 0;
}
