// libFuzzer: the tissue table's JSON parser. Accepted tables hold valid limits.
#include "vtkChainMailTissueTable.h"
#include "vtkNew.h"

#include <cmath>
#include <cstdlib>

extern "C" int LLVMFuzzerTestOneInput(const unsigned char* data, std::size_t size)
{
  vtkNew<vtkChainMailTissueTable> table;
  if (table->ParseJSON(std::string(reinterpret_cast<const char*>(data), size)))
  {
    for (int n = 0; n < table->GetNumberOfTissues(); ++n)
    {
      const vtkChainMailTissueTable::Tissue& t = table->GetTissue(n);
      for (int a = 0; a < 3; ++a)
      {
        if (!(t.Compression[a] > 0 && t.Compression[a] <= 1) || !(t.Stretch[a] >= 1) ||
          !(t.Shear[a] >= 0) || !std::isfinite(t.Stretch[a]) || !std::isfinite(t.Shear[a]))
        {
          std::abort();
        }
      }
    }
  }
  else if (table->GetLastError().empty())
  {
    std::abort();
  }
  return 0;
}
