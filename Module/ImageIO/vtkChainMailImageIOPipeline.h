// Pipeline plumbing shared by ChainMail::ImageIO's filters.

#ifndef vtkChainMailImageIOPipeline_h
#define vtkChainMailImageIOPipeline_h

#include "vtkSmartPointer.h" // For vtkSmartPointer

class vtkImageData;
class vtkInformation;
class vtkInformationVector;

namespace vtkChainMailImageIOPipeline
{
/**
 * Ask for the whole extent of every connected input of ports 0 .. ports-1: the filters
 * that use it need their images whole, whatever extent their output has.
 */
void RequestWholeInputs(vtkInformationVector** inputVector, int ports);

/**
 * `image` itself when its extent starts at (0, 0, 0), else a shallow copy whose extent does
 * and whose origin is the world position of the old first voxel: the same voxels at the same
 * places, indexed from 0 as the module's array arithmetic assumes.
 */
vtkSmartPointer<vtkImageData> ZeroBased(vtkImageData* image);

/** ZeroBased() for the geometry in pipeline information (extent, origin). */
void ZeroBasedInformation(vtkInformation* info);
}

#endif
