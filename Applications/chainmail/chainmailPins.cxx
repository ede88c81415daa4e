#include "chainmailPins.h"

#include "chainmailParse.h"

#include "vtkChainMailTissueTable.h"
#include "vtkDataArray.h"

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <set>
#include <vector>

namespace chainmail
{
std::vector<int> ParsePinLabels(const std::string& text)
{
  const std::string what = "--pin-labels " + Quote(text);
  std::vector<int> wanted;
  size_t start = 0;
  while (true)
  {
    const size_t comma = text.find(',', start);
    const std::string item =
      text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    errno = 0;
    char* end = nullptr;
    const long value = std::strtol(item.c_str(), &end, 10);
    if (!item.empty() && item[0] != ' ' && !*end && (errno == ERANGE || value > INT_MAX))
    {
      throw Failure(what + ": label " + Quote(item) + " is too large (labels go up to " +
        std::to_string(INT_MAX) + ")");
    }
    if (item.empty() || item[0] == ' ' || *end || errno || value < 1)
    {
      throw Failure(what + ": " + Quote(item) +
        " is not a label (a positive integer; label 0 is not part of the object)");
    }
    wanted.push_back(static_cast<int>(value));
    if (comma == std::string::npos)
    {
      break;
    }
    start = comma + 1;
  }
  return wanted;
}

void AnchorLabels(const std::string& text, const std::vector<int>& wanted, vtkDataArray* labels,
  const std::string& tablePath, vtkSmartPointer<vtkChainMailTissueTable>& table,
  const double compression[3], const double stretch[3], const double shear[3])
{
  const std::string what = "--pin-labels " + Quote(text);
  if (!labels)
  {
    throw Failure(what + " needs --labels (the tissue labels to anchor)");
  }
  std::set<long long> present;
  for (vtkIdType id = 0; id < labels->GetNumberOfTuples(); ++id)
  {
    present.insert(static_cast<long long>(labels->GetComponent(id, 0)));
  }
  for (int label : wanted)
  {
    if (!present.count(label))
    {
      throw Failure(what + ": no element has label " + std::to_string(label));
    }
    if (table && !table->FindTissue(label))
    {
      throw Failure(what + ": label " + std::to_string(label) + " is not in the tissue table " +
        Quote(tablePath));
    }
  }
  if (!table)
  {
    table = vtkSmartPointer<vtkChainMailTissueTable>::New();
    for (long long label : present)
    {
      if (label < 0)
      {
        throw Failure(what + ": the labels include " + std::to_string(label) +
          ", which only a tissue table (--tissues) can describe; tissues have labels > 0");
      }
      if (label == 0)
      {
        continue; // not part of the object
      }
      vtkChainMailTissueTable::Tissue t;
      t.Label = static_cast<int>(label);
      std::copy_n(compression, 3, t.Compression);
      std::copy_n(stretch, 3, t.Stretch);
      std::copy_n(shear, 3, t.Shear);
      table->SetTissue(t);
    }
  }
  for (int label : wanted)
  {
    vtkChainMailTissueTable::Tissue t = *table->FindTissue(label);
    t.Anchored = true;
    table->SetTissue(t);
  }
}
}
