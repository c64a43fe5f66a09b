// MeshLab filter plugin: sharp isosurfaces and sharp remeshing with shrec.
#ifndef FILTER_SHREC_H
#define FILTER_SHREC_H

#include <QObject>
#include <common/interfaces.h>

class FilterShrec : public QObject, public MeshFilterInterface
{
  Q_OBJECT
  MESHLAB_PLUGIN_IID_EXPORTER(MESH_FILTER_INTERFACE_IID)
  Q_INTERFACES(MeshFilterInterface)

public:
  enum
  {
    FP_SHREC_VOLUME,
    FP_SHREC_REMESH,
  };

  FilterShrec();
  ~FilterShrec() override;

  QString pluginName() const override;
  QString filterName(FilterIDType filter) const override;
  QString filterInfo(FilterIDType filter) const override;
  FilterClass getClass(QAction*) override;
  int getRequirements(QAction*) override;
  int postCondition(QAction*) const override;
  void initParameterSet(QAction*, MeshModel& m, RichParameterList& parlst) override;
  bool applyFilter(QAction* filter, MeshDocument& md, const RichParameterList& par,
    vcg::CallBackPos* cb) override;
  FILTER_ARITY filterArity(QAction*) const override;

private:
  bool run(QAction* filter, MeshDocument& md, const RichParameterList& par, vcg::CallBackPos* cb);
};

#endif
