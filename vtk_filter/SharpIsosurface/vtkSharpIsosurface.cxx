#include "vtkSharpIsosurface.h"

#include "vtkAlgorithm.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkExtentTranslator.h"
#include "vtkInformationIntegerRequestKey.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkMatrix3x3.h"
#include "vtkMultiProcessController.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkUnsignedCharArray.h"

#include "shrec/shrec.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkSharpIsosurface);

namespace
{

/// The extent of piece `piece` of `pieces` without ghost layers: the z slab
/// the pipeline gives it (the filter asks for z slabs).
void PieceExtent(int piece, int pieces, const int whole[6], int ext[6])
{
  vtkNew<vtkExtentTranslator> t;
  int w[6];
  std::copy(whole, whole + 6, w);
  t->PieceToExtentThreadSafe(piece, pieces, 0, w, ext, vtkExtentTranslator::Z_SLAB_MODE, 0);
}

/// The host's progress bar and abort flag, as the core's progress sink.
class FilterProgress : public shrec::ProgressSink
{
public:
  explicit FilterProgress(vtkSharpIsosurface* filter)
    : Filter(filter)
  {
  }
  bool report(rust::Str stage, double fraction) override
  {
    const std::string text(stage.data(), stage.size());
    this->Filter->SetProgressText(text.c_str());
    this->Filter->UpdateProgress(fraction);
    return !this->Filter->GetAbortExecute();
  }

private:
  vtkSharpIsosurface* Filter;
};

shrec::MeshData Run(vtkDataArray* scalars, vtkIdType count, const shrec::GridGeometry& geometry,
  const float* gradients, std::size_t gradient_count, const shrec::ExtractSettings& settings,
  shrec::ProgressSink& progress)
{
  void* p = scalars->GetVoidPointer(0);
  switch (scalars->GetDataType())
  {
    case VTK_UNSIGNED_CHAR:
      return shrec::extract(static_cast<const std::uint8_t*>(p), count, geometry, gradients,
        gradient_count, settings, progress);
    case VTK_SHORT:
      return shrec::extract(static_cast<const std::int16_t*>(p), count, geometry, gradients,
        gradient_count, settings, progress);
    case VTK_UNSIGNED_SHORT:
      return shrec::extract(static_cast<const std::uint16_t*>(p), count, geometry, gradients,
        gradient_count, settings, progress);
    case VTK_INT:
      return shrec::extract(static_cast<const std::int32_t*>(p), count, geometry, gradients,
        gradient_count, settings, progress);
    case VTK_FLOAT:
      return shrec::extract(static_cast<const float*>(p), count, geometry, gradients,
        gradient_count, settings, progress);
    default:
      return shrec::extract(static_cast<const double*>(p), count, geometry, gradients,
        gradient_count, settings, progress);
  }
}

bool ReadDirectly(vtkDataArray* a)
{
  switch (a->GetDataType())
  {
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_FLOAT:
    case VTK_DOUBLE:
      return a->HasStandardMemoryLayout();
    default:
      return false;
  }
}

} // namespace

vtkSharpIsosurface::vtkSharpIsosurface()
{
  // The default arrays: the active point scalars and point vectors.
  this->SetInputArrayToProcess(0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS,
    vtkDataSetAttributes::SCALARS);
  this->SetInputArrayToProcess(1, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS,
    vtkDataSetAttributes::VECTORS);
}

vtkSharpIsosurface::~vtkSharpIsosurface() = default;

int vtkSharpIsosurface::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  return 1;
}

int vtkSharpIsosurface::RequestUpdateExtent(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  const int pieces = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES());
  if (pieces > 1)
  {
    // Pieces as z slabs, each with GhostLayers layers on both sides: what
    // the algorithm reads around the triangles a piece owns.
    inInfo->Set(vtkExtentTranslator::UPDATE_SPLIT_MODE(), vtkExtentTranslator::Z_SLAB_MODE);
    inInfo->Set(
      vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_GHOST_LEVELS(), this->GhostLayers);
  }
  return 1;
}

int vtkSharpIsosurface::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkImageData* input = vtkImageData::GetData(inputVector[0]);
  vtkPolyData* output = vtkPolyData::GetData(outputVector);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkInformation* inInfo = inputVector[0]->GetInformationObject(0);
  if (!input || !output)
  {
    vtkErrorMacro("Sharp Isosurface needs image data (vtkImageData) as input.");
    return 0;
  }
  vtkDataArray* scalars = this->GetInputArrayToProcess(0, inputVector);
  if (!scalars)
  {
    vtkErrorMacro("No point scalars to contour: choose a point data array "
                  "(SetInputArrayToProcess(0, ...)).");
    return 0;
  }
  if (scalars->GetNumberOfComponents() != 1)
  {
    vtkErrorMacro("Array \"" << (scalars->GetName() ? scalars->GetName() : "")
                             << "\" has " << scalars->GetNumberOfComponents()
                             << " components; Sharp Isosurface contours a scalar array.");
    return 0;
  }

  int ext[6], whole[6];
  input->GetExtent(ext);
  inInfo->Get(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole);
  const int piece = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_PIECE_NUMBER());
  const int pieces = outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_NUMBER_OF_PIECES());
  const bool inPieces = pieces > 1;
  const std::size_t dims[3] = { std::size_t(ext[1] - ext[0] + 1), std::size_t(ext[3] - ext[2] + 1),
    std::size_t(ext[5] - ext[4] + 1) };
  const vtkIdType count = vtkIdType(dims[0] * dims[1] * dims[2]);
  if (scalars->GetNumberOfTuples() != count)
  {
    vtkErrorMacro("Array \"" << (scalars->GetName() ? scalars->GetName() : "") << "\" has "
                             << scalars->GetNumberOfTuples() << " values for " << count
                             << " points.");
    return 0;
  }

  // Samples the core reads in place; other types and layouts once converted.
  vtkSmartPointer<vtkDataArray> samples = scalars;
  if (!ReadDirectly(scalars))
  {
    auto converted = vtkSmartPointer<vtkDoubleArray>::New();
    converted->DeepCopy(scalars);
    samples = converted;
  }

  // The image's axes: index space is what the core sees; points go back
  // through the direction matrix.
  double spacing[3], origin[3];
  input->GetSpacing(spacing);
  input->GetOrigin(origin);
  vtkMatrix3x3* direction = input->GetDirectionMatrix();
  const bool rotated = direction && !direction->IsIdentity();

  std::vector<float> gradientCopy;
  const float* gradients = nullptr;
  std::size_t gradientCount = 0;
  if (this->GradientSource == INPUT_ARRAY && this->Method != MARCHING_CUBES)
  {
    vtkDataArray* g = this->GetInputArrayToProcess(1, inputVector);
    if (!g || g->GetNumberOfComponents() != 3 || g->GetNumberOfTuples() != count)
    {
      vtkErrorMacro("Gradient source is the input array, but there is no 3-component point "
                    "array of gradients with one vector per point (SetInputArrayToProcess(1, "
                    "...)); choose one, or compute reliable gradients.");
      return 0;
    }
    if (g->GetDataType() == VTK_FLOAT && g->HasStandardMemoryLayout() && !rotated)
    {
      gradients = static_cast<const float*>(g->GetVoidPointer(0));
    }
    else
    {
      gradientCopy.resize(3 * std::size_t(count));
      double d[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
      if (rotated)
      {
        std::copy(direction->GetData(), direction->GetData() + 9, d);
      }
      for (vtkIdType i = 0; i < count; ++i)
      {
        double v[3];
        g->GetTuple(i, v);
        // World gradients into index axes: the transpose of the direction.
        for (int c = 0; c < 3; ++c)
        {
          gradientCopy[3 * i + c] = float(d[c] * v[0] + d[3 + c] * v[1] + d[6 + c] * v[2]);
        }
      }
      gradients = gradientCopy.data();
    }
    gradientCount = 3 * std::size_t(count);
  }

  shrec::ExtractSettings settings = shrec::default_extract_settings();
  settings.has_isovalue = true;
  settings.isovalue = this->IsoValue;
  const shrec::Method methods[] = { shrec::Method::Shrec, shrec::Method::Dc,
    shrec::Method::MergeSharp, shrec::Method::Mc };
  settings.method = methods[this->Method];
  const shrec::GradientSource sources[] = { shrec::GradientSource::Input,
    shrec::GradientSource::Reliable, shrec::GradientSource::Central };
  settings.gradient_source = sources[this->GradientSource];
  settings.neighbourhood = std::uint32_t(std::max(0, this->GradientNeighborhood));
  settings.singular_value_threshold = this->SingularValueThreshold;
  const shrec::Inside sides[] = { shrec::Inside::Auto, shrec::Inside::Below,
    shrec::Inside::Above };
  settings.inside = sides[this->Inside];

  // The grid the core sees starts at the input's first point (serial) or at
  // the whole extent's first point (a piece of a larger grid).
  const int* base = inPieces ? whole : ext;
  shrec::GridGeometry geometry{ { dims[0], dims[1], dims[2] }, { spacing[0], spacing[1], spacing[2] },
    { origin[0] + base[0] * spacing[0], origin[1] + base[2] * spacing[1],
      origin[2] + base[4] * spacing[2] } };
  if (inPieces)
  {
    if (ext[0] != whole[0] || ext[1] != whole[1] || ext[2] != whole[2] || ext[3] != whole[3])
    {
      vtkErrorMacro("A piece must span the whole x and y extent; got extent "
        << ext[0] << " " << ext[1] << " " << ext[2] << " " << ext[3] << " " << ext[4] << " "
        << ext[5]);
      return 0;
    }
    if (this->Method == MARCHING_CUBES)
    {
      vtkErrorMacro("Marching Cubes runs on one piece only; in parallel use SHREC, dual "
                    "contouring or MergeSharp (or ParaView's Contour filter).");
      return 0;
    }
    const int layers = whole[5] - whole[4];
    // The piece owns the cube layers from its first vertex layer to its
    // last (the next piece starts at that one).
    int own[6];
    PieceExtent(piece, pieces, whole, own);
    const int first = own[4] - whole[4], end = own[5] - whole[4];
    if (first >= end || own[1] < own[0])
    {
      return 1; // more pieces than layers: nothing owned here
    }
    if (ext[4] > own[4] || ext[5] < own[5])
    {
      vtkErrorMacro("The input piece (z " << ext[4] << " to " << ext[5]
        << ") does not hold this piece's own layers (z " << own[4] << " to " << own[5] << ").");
      return 0;
    }
    if (this->Inside == INSIDE_AUTO)
    {
      // The side touching the grid boundary less, counted over the whole
      // grid: each piece counts the boundary points of its own layers.
      const int nx = int(dims[0]), ny = int(dims[1]);
      const int lastLayer = (end == layers) ? end : end - 1;
      double counts[2] = { 0, 0 }; // below, all
      for (int k = first; k <= lastLayer; ++k)
      {
        const int local = k - (ext[4] - whole[4]);
        const bool cap = (k == 0 || k == layers);
        for (int j = 0; j < ny; ++j)
        {
          for (int i = 0; i < nx; ++i)
          {
            if (cap || j == 0 || j == ny - 1 || i == 0 || i == nx - 1)
            {
              const double v = scalars->GetComponent(vtkIdType(i) + vtkIdType(nx) * (j + vtkIdType(ny) * local), 0);
              counts[0] += v < this->IsoValue;
              counts[1] += 1;
            }
          }
        }
      }
      vtkMultiProcessController* c = vtkMultiProcessController::GetGlobalController();
      if (c && c->GetNumberOfProcesses() > 1)
      {
        double sum[2];
        c->AllReduce(counts, sum, 2, vtkCommunicator::SUM_OP);
        counts[0] = sum[0];
        counts[1] = sum[1];
      }
      settings.inside = counts[0] <= counts[1] - counts[0] ? shrec::Inside::Below
                                                           : shrec::Inside::Above;
    }
    std::ostringstream json;
    json << "{\"piece\": {\"whole_layers\": " << layers + 1
         << ", \"first_layer\": " << ext[4] - whole[4] << ", \"core\": [" << first << ", "
         << end << "]}}";
    settings.json = json.str();
  }

  FilterProgress progress(this);
  shrec::MeshData mesh;
  try
  {
    mesh = Run(samples, count, geometry, gradients, gradientCount, settings, progress);
  }
  catch (const shrec::Cancelled&)
  {
    vtkWarningMacro("Sharp Isosurface cancelled.");
    return 1;
  }
  catch (const shrec::Error& e)
  {
    vtkErrorMacro("Sharp Isosurface: " << e.what());
    return 0;
  }

  const vtkIdType nv = vtkIdType(mesh.positions.size() / 3);
  const vtkIdType nt = vtkIdType(mesh.triangles.size() / 3);
  vtkNew<vtkFloatArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(nv);
  float* xyz = coords->GetPointer(0);
  std::memcpy(xyz, mesh.positions.data(), sizeof(float) * mesh.positions.size());
  bool flip = false;
  if (rotated)
  {
    const double* d = direction->GetData();
    flip = direction->Determinant() < 0;
    for (vtkIdType v = 0; v < nv; ++v)
    {
      double r[3] = { xyz[3 * v] - origin[0], xyz[3 * v + 1] - origin[1], xyz[3 * v + 2] - origin[2] };
      for (int c = 0; c < 3; ++c)
      {
        xyz[3 * v + c] = float(origin[c] + d[3 * c] * r[0] + d[3 * c + 1] * r[1] + d[3 * c + 2] * r[2]);
      }
    }
  }
  vtkNew<vtkPoints> points;
  points->SetData(coords);

  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(nt + 1);
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfValues(3 * nt);
  for (vtkIdType t = 0; t <= nt; ++t)
  {
    offsets->SetValue(t, 3 * t);
  }
  for (vtkIdType t = 0; t < nt; ++t)
  {
    const std::uint32_t* tri = mesh.triangles.data() + 3 * t;
    connectivity->SetValue(3 * t, tri[0]);
    connectivity->SetValue(3 * t + 1, flip ? tri[2] : tri[1]);
    connectivity->SetValue(3 * t + 2, flip ? tri[1] : tri[2]);
  }
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);

  vtkNew<vtkUnsignedCharArray> kinds;
  kinds->SetName("FeatureKind");
  kinds->SetNumberOfValues(nv);
  std::copy(mesh.feature_kinds.begin(), mesh.feature_kinds.end(), kinds->GetPointer(0));

  output->SetPoints(points);
  output->SetPolys(polys);
  output->GetPointData()->AddArray(kinds);
  if (this->ComputeNormals)
  {
    vtkNew<vtkFloatArray> normals;
    normals->SetName("Normals");
    normals->SetNumberOfComponents(3);
    normals->SetNumberOfTuples(nt);
    for (vtkIdType t = 0; t < nt; ++t)
    {
      const vtkIdType a = connectivity->GetValue(3 * t), b = connectivity->GetValue(3 * t + 1),
                      c = connectivity->GetValue(3 * t + 2);
      const float* p = xyz + 3 * a;
      const float* q = xyz + 3 * b;
      const float* r = xyz + 3 * c;
      double u[3] = { q[0] - p[0], q[1] - p[1], q[2] - p[2] };
      double w[3] = { r[0] - p[0], r[1] - p[1], r[2] - p[2] };
      double n[3] = { u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0] };
      const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
      for (int k = 0; k < 3; ++k)
      {
        normals->SetComponent(t, k, len > 0 ? n[k] / len : 0.0);
      }
    }
    output->GetCellData()->SetNormals(normals);
  }
  return 1;
}

void vtkSharpIsosurface::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "IsoValue: " << this->IsoValue << "\n";
  os << indent << "Method: " << this->Method << "\n";
  os << indent << "GradientSource: " << this->GradientSource << "\n";
  os << indent << "GradientNeighborhood: " << this->GradientNeighborhood << "\n";
  os << indent << "SingularValueThreshold: " << this->SingularValueThreshold << "\n";
  os << indent << "Inside: " << this->Inside << "\n";
  os << indent << "ComputeNormals: " << this->ComputeNormals << "\n";
  os << indent << "GhostLayers: " << this->GhostLayers << "\n";
}
