// libFuzzer: the moves-file parser (vtkChainMailMoveList, the one parser of the CLI and the
// viewer). Any input gives entries or an error whose text is one line naming a line.
#include "vtkChainMailMoveList.h"
#include "vtkNew.h"

#include <cmath>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size)
{
  vtkNew<vtkChainMailMoveList> list;
  if (!list->Parse(std::string(reinterpret_cast<const char*>(data), size), "moves.txt"))
  {
    const std::string& why = list->GetLastError();
    if (why.find('\n') != std::string::npos || list->GetLastErrorLine() < 1 ||
      why.rfind("moves.txt:" + std::to_string(list->GetLastErrorLine()) + ": ", 0) != 0)
    {
      std::abort();
    }
    return 0;
  }
  for (int n = 0; n < list->GetNumberOfEntries(); ++n)
  {
    // An entry that passed the parser must be usable.
    const vtkChainMailMoveList::Entry& e = list->GetEntry(n);
    const double* v = e.Kind == vtkChainMailMoveList::CUT ? e.Blade : e.Target;
    const int count = e.Kind == vtkChainMailMoveList::CUT ? 12 : 3;
    for (int a = 0; a < count; ++a)
    {
      if (!std::isfinite(v[a]))
      {
        std::abort();
      }
    }
    if (e.Line < 1 || (e.Kind != vtkChainMailMoveList::MOVE && e.Kind != vtkChainMailMoveList::CUT))
    {
      std::abort();
    }
  }
  return 0;
}
