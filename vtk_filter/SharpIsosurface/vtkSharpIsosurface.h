/**
 * @class vtkSharpIsosurface
 * @brief Isosurface of image data with its sharp edges and corners kept
 * (the SHREC algorithm).
 *
 * Takes vtkImageData with point scalars of any common type (chosen with
 * SetInputArrayToProcess(0, ...)) and, optionally, a 3-component point
 * array of gradients (SetInputArrayToProcess(1, ...), used when
 * GradientSource is INPUT_ARRAY). Produces triangles, counter-clockwise seen
 * from outside the solid, with the point data array "FeatureKind" (0
 * smooth, 1 on a sharp edge, 2 a corner) and, with ComputeNormals, the cell
 * normals of the triangles (exact, so sharp edges stay sharp when shaded).
 *
 * In a parallel pipeline each piece is a slab of z layers: the filter asks
 * upstream for its slab plus GhostLayers layers on each side and emits only
 * the triangles its slab owns, so that all pieces together are exactly the
 * serial mesh.
 */
#ifndef vtkSharpIsosurface_h
#define vtkSharpIsosurface_h

#include "ShrecSharpIsosurfaceModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class SHRECSHARPISOSURFACE_EXPORT vtkSharpIsosurface : public vtkPolyDataAlgorithm
{
public:
  static vtkSharpIsosurface* New();
  vtkTypeMacro(vtkSharpIsosurface, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Methods
  {
    SHREC = 0,
    DUAL_CONTOURING = 1,
    MERGE_SHARP = 2,
    MARCHING_CUBES = 3
  };
  enum GradientSources
  {
    INPUT_ARRAY = 0,
    RELIABLE = 1,
    CENTRAL = 2
  };
  enum InsideSides
  {
    INSIDE_AUTO = 0,
    INSIDE_BELOW = 1,
    INSIDE_ABOVE = 2
  };

  ///@{
  /// The isovalue.
  vtkSetMacro(IsoValue, double);
  vtkGetMacro(IsoValue, double);
  ///@}

  ///@{
  /// SHREC (default), plain dual contouring, MergeSharp or Marching Cubes.
  vtkSetClampMacro(Method, int, SHREC, MARCHING_CUBES);
  vtkGetMacro(Method, int);
  ///@}

  ///@{
  /// Where gradients come from: the input array (exact gradients), reliable
  /// gradients computed from the scalars (default; for scans), or central
  /// differences.
  vtkSetClampMacro(GradientSource, int, INPUT_ARRAY, CENTRAL);
  vtkGetMacro(GradientSource, int);
  ///@}

  ///@{
  /// k of the k x k x k gradient neighbourhood: 3, 5, 7 or 9; 0 (default)
  /// chooses 3 for input gradients and 7 for computed ones.
  vtkSetMacro(GradientNeighborhood, int);
  vtkGetMacro(GradientNeighborhood, int);
  ///@}

  ///@{
  /// Singular values at most this fraction of the largest count as zero
  /// (the SHREC paper's epsilon); 0 (default) keeps the core's default.
  vtkSetClampMacro(SingularValueThreshold, double, 0.0, 1.0);
  vtkGetMacro(SingularValueThreshold, double);
  ///@}

  ///@{
  /// Which side of the isovalue is the solid: auto (the side touching the
  /// grid boundary less), below or above.
  vtkSetClampMacro(Inside, int, INSIDE_AUTO, INSIDE_ABOVE);
  vtkGetMacro(Inside, int);
  ///@}

  ///@{
  /// Add the triangles' normals as cell data "Normals".
  vtkSetMacro(ComputeNormals, bool);
  vtkGetMacro(ComputeNormals, bool);
  vtkBooleanMacro(ComputeNormals, bool);
  ///@}

  ///@{
  /// Ghost z layers read on each side of a piece in parallel (default 16).
  vtkSetClampMacro(GhostLayers, int, 1, 256);
  vtkGetMacro(GhostLayers, int);
  ///@}

protected:
  vtkSharpIsosurface();
  ~vtkSharpIsosurface() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  int RequestUpdateExtent(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double IsoValue = 0.0;
  int Method = SHREC;
  int GradientSource = RELIABLE;
  int GradientNeighborhood = 0;
  double SingularValueThreshold = 0.0;
  int Inside = INSIDE_AUTO;
  bool ComputeNormals = false;
  int GhostLayers = 16;

private:
  vtkSharpIsosurface(const vtkSharpIsosurface&) = delete;
  void operator=(const vtkSharpIsosurface&) = delete;
};

#endif
