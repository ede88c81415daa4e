// Anchored tissues for the chainmail tool (issue 14): --pin-labels.

#ifndef chainmailPins_h
#define chainmailPins_h

#include "vtkSmartPointer.h"

#include <string>
#include <vector>

class vtkChainMailTissueTable;
class vtkDataArray;

namespace chainmail
{
// The labels of --pin-labels L1,L2,...: positive integers (throws Failure naming the option
// and the piece). Needs no file: checked with the command line.
std::vector<int> ParsePinLabels(const std::string& text);

// Anchor the tissues of the labels `wanted` (ParsePinLabels of `text`) of `labels` (the grid's
// label array). Each must be a label that some element has and, with a tissue table, one of
// its tissues. Without a table one is made with the uniform limits (compression, stretch,
// shear) for every label present, which deforms exactly as those limits do, so that the
// labels can be anchored. Throws Failure naming the option and the label.
void AnchorLabels(const std::string& text, const std::vector<int>& wanted, vtkDataArray* labels,
  const std::string& tablePath, vtkSmartPointer<vtkChainMailTissueTable>& table,
  const double compression[3], const double stretch[3], const double shear[3]);
}

#endif
