// Two filters in "Remeshing, Simplification and Reconstruction":
//  - Sharp Isosurface from Volume File (SHREC): a NRRD file's isosurface as a
//    new layer;
//  - Sharp Remesh (SHREC): the current layer rebuilt through its signed
//    distance, as a new layer beside it.
// The feature kind of each vertex (0 smooth, 1 edge, 2 corner) is stored as
// vertex quality and, optionally, colour.
#include "filter_shrec.h"

#include <QFileInfo>
#include <vcg/complex/allocate.h>

#include "shrec.h"
#include "shrec/shrec.hpp"

#include <sstream>
#include <string>
#include <vector>

namespace
{

const QStringList METHODS = { "SHREC (sharp)", "Dual contouring", "MergeSharp", "Marching Cubes" };
const char* METHOD_NAMES[] = { "shrec", "dc", "mergesharp", "mc" };

// MeshLab's progress callback (a function pointer, passed by address) as
// shrec's; MeshLab 2020.09's callback has no cancel.
int progress_to_meshlab(void* user, const char* stage, double fraction)
{
  vcg::CallBackPos* cb = *static_cast<vcg::CallBackPos**>(user);
  if (cb)
  {
    cb(int(100 * fraction), stage);
  }
  return 0;
}

class MeshLabProgress : public shrec::ProgressSink
{
public:
  explicit MeshLabProgress(vcg::CallBackPos* cb)
    : cb(cb)
  {
  }
  bool report(rust::Str stage, double fraction) override
  {
    const std::string text(stage.data(), stage.size());
    progress_to_meshlab(&cb, text.c_str(), fraction);
    return true;
  }

private:
  vcg::CallBackPos* cb;
};

// Fill `m` from flat arrays, with the feature kinds as vertex quality and,
// with `colour`, as vertex colour.
void fill(MeshModel& m, const float* positions, std::size_t nv, const std::uint32_t* triangles,
  std::size_t nt, const std::uint8_t* kinds, bool colour)
{
  CMeshO& cm = m.cm;
  m.updateDataMask(MeshModel::MM_VERTQUALITY);
  if (colour)
  {
    m.updateDataMask(MeshModel::MM_VERTCOLOR);
  }
  auto vi = vcg::tri::Allocator<CMeshO>::AddVertices(cm, nv);
  std::vector<CMeshO::VertexPointer> verts(nv);
  for (std::size_t v = 0; v < nv; ++v, ++vi)
  {
    verts[v] = &*vi;
    vi->P() = Point3m(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
    vi->Q() = Scalarm(kinds[v]);
    if (colour)
    {
      vi->C() = kinds[v] == 2 ? vcg::Color4b(250, 200, 0, 255)
        : kinds[v] == 1       ? vcg::Color4b(220, 40, 40, 255)
                              : vcg::Color4b(180, 180, 180, 255);
    }
  }
  auto fi = vcg::tri::Allocator<CMeshO>::AddFaces(cm, nt);
  for (std::size_t t = 0; t < nt; ++t, ++fi)
  {
    for (int c = 0; c < 3; ++c)
    {
      fi->V(c) = verts[triangles[3 * t + c]];
    }
  }
  m.UpdateBoxAndNormals();
}

} // namespace

FilterShrec::FilterShrec()
{
  typeList << FP_SHREC_VOLUME << FP_SHREC_REMESH;
  for (FilterIDType t : types())
  {
    actionList << new QAction(filterName(t), this);
  }
}

FilterShrec::~FilterShrec() = default;

QString FilterShrec::pluginName() const
{
  return "FilterShrec";
}

QString FilterShrec::filterName(FilterIDType filter) const
{
  switch (filter)
  {
    case FP_SHREC_VOLUME:
      return QString("Sharp Isosurface from Volume File (SHREC)");
    case FP_SHREC_REMESH:
      return QString("Sharp Remesh (SHREC)");
  }
  return QString();
}

QString FilterShrec::filterInfo(FilterIDType filter) const
{
  switch (filter)
  {
    case FP_SHREC_VOLUME:
      return tr("Creates a new layer with the isosurface of a volume file (NRRD), with its sharp "
                "edges and corners kept by the SHREC algorithm: a sharp edge becomes one chain of "
                "mesh edges and a corner one vertex. Vertex quality holds each vertex's feature "
                "kind: 0 smooth, 1 on a sharp edge, 2 a corner.");
    case FP_SHREC_REMESH:
      return tr("Rebuilds the current layer through its signed distance on a regular grid, with "
                "sharp edges and corners kept (SHREC): the result is closed and manifold whatever "
                "the input (holes, non-manifold edges, self-intersections), a sharper alternative "
                "to Uniform Mesh Resampling. Creates a new layer and keeps the original. Vertex "
                "quality holds each vertex's feature kind: 0 smooth, 1 edge, 2 corner.");
  }
  return QString();
}

FilterShrec::FilterClass FilterShrec::getClass(QAction*)
{
  return MeshFilterInterface::Remeshing;
}

int FilterShrec::getRequirements(QAction* a)
{
  return ID(a) == FP_SHREC_REMESH ? int(MeshModel::MM_VERTCOORD | MeshModel::MM_FACEVERT)
                                  : int(MeshModel::MM_NONE);
}

int FilterShrec::postCondition(QAction*) const
{
  return MeshModel::MM_ALL;
}

MeshFilterInterface::FILTER_ARITY FilterShrec::filterArity(QAction* a) const
{
  return ID(a) == FP_SHREC_REMESH ? SINGLE_MESH : NONE;
}

void FilterShrec::initParameterSet(QAction* a, MeshModel& m, RichParameterList& par)
{
  if (ID(a) == FP_SHREC_VOLUME)
  {
    par.addParam(RichOpenFile("volumeFile", "", QStringList() << "*.nrrd" << "*.nhdr",
      "Volume File", "The NRRD volume (any sample type, raw or gzip, attached or detached header)."));
    par.addParam(RichBool("defaultIsovalue", true, "Default Isovalue",
      "Use the isovalue the file records (shrec gen writes it), else the middle of the value range."));
    par.addParam(RichFloat("isovalue", 0.0f, "Isovalue", "The isovalue when not the default."));
    par.addParam(RichEnum("gradients", 0, QStringList() << "Reliable" << "Central differences",
      "Gradients", "Reliable gradients are computed from the scalars and left out near sharp "
                   "features, where differences are wrong (for scans)."));
    par.addParam(RichEnum("neighbourhood", 0, QStringList() << "Automatic (7)" << "3" << "5" << "7" << "9",
      "Gradient Neighbourhood", "The k x k x k neighbourhood whose gradients place each vertex."));
  }
  else
  {
    const float diagonal = m.cm.bbox.Diag();
    par.addParam(RichEnum("resolution", 0,
      QStringList() << "Cubes along the longest side" << "Voxel size", "Resolution",
      "Set the grid by a number of cubes along the bounding box's longest side, or by an "
      "absolute voxel size."));
    par.addParam(RichInt("cubes", 200, "Cubes", "Cubes along the longest side of the bounding box."));
    par.addParam(RichAbsPerc("voxelSize", diagonal / 200, 0, diagonal, "Voxel Size",
      "Cube edge length, in world units or as a percentage of the bounding box diagonal."));
  }
  par.addParam(RichEnum("method", 0, METHODS, "Method",
    "SHREC keeps sharp edges and corners; the others are there to compare with."));
  par.addParam(RichBool("colourByFeature", true, "Colour by Feature",
    "Also colour the vertices: grey smooth, red on a sharp edge, yellow a corner."));
}

bool FilterShrec::applyFilter(
  QAction* filter, MeshDocument& md, const RichParameterList& par, vcg::CallBackPos* cb)
{
  const bool ok = run(filter, md, par, cb);
  if (!ok)
  {
    // The dialog shows errorMessage; meshlabserver prints only the log.
    Log(GLLogStream::WARNING, errorMessage.toStdString());
  }
  return ok;
}

bool FilterShrec::run(
  QAction* filter, MeshDocument& md, const RichParameterList& par, vcg::CallBackPos* cb)
{
  const int method = par.getEnum("method");
  const bool colour = par.getBool("colourByFeature");
  if (ID(filter) == FP_SHREC_VOLUME)
  {
    const QString path = par.getOpenFileName("volumeFile");
    if (path.isEmpty() || !QFileInfo(path).isFile())
    {
      errorMessage = QString("SHREC: the volume file \"%1\" does not exist").arg(path);
      return false;
    }
    std::ostringstream options;
    options << "{\"method\": \"" << METHOD_NAMES[method] << "\", \"gradients\": \""
            << (par.getEnum("gradients") == 0 ? "reliable" : "central") << "\"";
    if (!par.getBool("defaultIsovalue"))
    {
      options << ", \"isovalue\": " << par.getFloat("isovalue");
    }
    const int ks[] = { 0, 3, 5, 7, 9 };
    if (par.getEnum("neighbourhood") > 0 && method != 3)
    {
      options << ", \"neighbourhood\": " << ks[par.getEnum("neighbourhood")];
    }
    options << "}";
    shrec_result* r = nullptr;
    const int st = shrec_extract_file(path.toUtf8().constData(), nullptr, options.str().c_str(),
      progress_to_meshlab, &cb, &r);
    if (st != SHREC_STATUS_OK)
    {
      errorMessage = QString("SHREC: %1").arg(QString::fromUtf8(shrec_last_error()));
      return false;
    }
    const std::size_t nv = shrec_result_vertex_count(r), nt = shrec_result_triangle_count(r);
    std::vector<float> positions(3 * nv);
    std::vector<std::uint32_t> triangles(3 * nt);
    std::vector<std::uint8_t> kinds(nv);
    shrec_result_copy_positions(r, positions.data(), positions.size());
    shrec_result_copy_triangles(r, triangles.data(), triangles.size());
    shrec_result_copy_feature_kinds(r, kinds.data(), kinds.size());
    shrec_result_free(r);
    MeshModel* m = md.addNewMesh(path, QFileInfo(path).completeBaseName());
    fill(*m, positions.data(), nv, triangles.data(), nt, kinds.data(), colour);
    return true;
  }

  MeshModel& source = *md.mm();
  CMeshO& cm = source.cm;
  // Compact copies: the layer may hold deleted vertices and faces.
  std::vector<float> positions;
  std::vector<int> index(cm.vert.size(), -1);
  for (std::size_t v = 0; v < cm.vert.size(); ++v)
  {
    if (!cm.vert[v].IsD())
    {
      index[v] = int(positions.size() / 3);
      for (int c = 0; c < 3; ++c)
      {
        positions.push_back(float(cm.vert[v].P()[c]));
      }
    }
  }
  std::vector<std::uint32_t> triangles;
  for (const auto& f : cm.face)
  {
    if (!f.IsD())
    {
      for (int c = 0; c < 3; ++c)
      {
        triangles.push_back(std::uint32_t(index[vcg::tri::Index(cm, f.cV(c))]));
      }
    }
  }
  shrec::RemeshSettings settings = shrec::default_remesh_settings();
  if (par.getEnum("resolution") == 0)
  {
    settings.cubes = std::uint32_t(std::max(0, par.getInt("cubes")));
  }
  else
  {
    settings.voxel_size = par.getAbsPerc("voxelSize");
  }
  const shrec::Method methods[] = { shrec::Method::Shrec, shrec::Method::Dc,
    shrec::Method::MergeSharp, shrec::Method::Mc };
  settings.method = methods[method];
  MeshLabProgress progress(cb);
  try
  {
    shrec::MeshData out = shrec::remesh(positions.data(), positions.size(), triangles.data(),
      triangles.size(), settings, progress);
    MeshModel* m = md.addNewMesh("", source.label() + " sharp");
    fill(*m, out.positions.data(), out.positions.size() / 3, out.triangles.data(),
      out.triangles.size() / 3, out.feature_kinds.data(), colour);
  }
  catch (const shrec::Error& e)
  {
    errorMessage = QString("SHREC: %1").arg(QString::fromUtf8(e.what()));
    return false;
  }
  return true;
}

MESHLAB_PLUGIN_NAME_EXPORTER(FilterShrec)
