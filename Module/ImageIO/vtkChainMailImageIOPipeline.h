// Pipeline plumbing shared by ChainMail::ImageIO's filters.

#ifndef vtkChainMailImageIOPipeline_h
#define vtkChainMailImageIOPipeline_h

class vtkInformationVector;

namespace vtkChainMailImageIOPipeline
{
/**
 * Ask for the whole extent of every connected input of ports 0 .. ports-1: the filters
 * that use it need their images whole, whatever extent their output has.
 */
void RequestWholeInputs(vtkInformationVector** inputVector, int ports);
}

#endif
