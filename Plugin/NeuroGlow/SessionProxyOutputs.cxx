#include "SessionProxyOutputs.h"

#include <vtkAbstractArray.h>
#include <vtkAlgorithm.h>
#include <vtkDataObject.h>
#include <vtkImageData.h>
#include <vtkPVDataInformation.h>
#include <vtkSMPropertyHelper.h>
#include <vtkSMSessionProxyManager.h>
#include <vtkSMSourceProxy.h>
#include <vtkTable.h>
#include <vtkType.h>

namespace
{
int InformationInt(vtkSMSourceProxy* proxy, const char* name)
{
  proxy->UpdatePropertyInformation(proxy->GetProperty(name));
  return vtkSMPropertyHelper(proxy, name).GetAsInt();
}
} // namespace

double StatusNumber(vtkTable* status, const char* name, double fallback)
{
  vtkAbstractArray* column = status ? status->GetColumnByName(name) : nullptr;
  return column && column->GetNumberOfTuples() > 0 ? column->GetVariantValue(0).ToDouble() : fallback;
}

SessionProxyOutputs::SessionProxyOutputs(vtkSMSourceProxy* session)
  : Source(session)
{
}

SessionProxyOutputs::~SessionProxyOutputs() = default;

vtkSmartPointer<vtkDataObject> SessionProxyOutputs::Deliver(int port, int dataType)
{
  // New delivery proxies each time, as pvpython's Fetch makes them: the client's half of
  // ClientServerMoveData must execute exactly when the server's half sends, and a kept one
  // would not (the client sees no change upstream while the server does).
  vtkSMSessionProxyManager* pxm = this->Source->GetSessionProxyManager();
  vtkSmartPointer<vtkSMSourceProxy> reduce, move;
  reduce.TakeReference(vtkSMSourceProxy::SafeDownCast(pxm->NewProxy("filters", "ReductionFilter")));
  move.TakeReference(vtkSMSourceProxy::SafeDownCast(pxm->NewProxy("filters", "ClientServerMoveData")));
  if (!reduce || !move)
  {
    return nullptr;
  }
  vtkSMPropertyHelper(reduce, "Input").Set(this->Source, port);
  vtkSMPropertyHelper(reduce, "PassThrough").Set(0); // the first server process's data: the session's
  reduce->UpdateVTKObjects();
  reduce->UpdatePipeline();
  vtkSMPropertyHelper(move, "Input").Set(reduce);
  vtkSMPropertyHelper(move, "OutputDataType").Set(dataType);
  if (dataType == VTK_IMAGE_DATA) // an image is moved with its extent
  {
    vtkSMPropertyHelper(move, "WholeExtent").Set(reduce->GetDataInformation(0)->GetExtent(), 6);
  }
  move->UpdateVTKObjects();
  move->UpdatePipeline();
  auto* algorithm = vtkAlgorithm::SafeDownCast(move->GetClientSideObject());
  vtkDataObject* delivered = algorithm ? algorithm->GetOutputDataObject(0) : nullptr;
  if (!delivered)
  {
    return nullptr;
  }
  vtkSmartPointer<vtkDataObject> copy;
  copy.TakeReference(delivered->NewInstance());
  copy->ShallowCopy(delivered);
  return copy;
}

int SessionProxyOutputs::SnapshotVersion() const
{
  return InformationInt(this->Source, "SnapshotVersion");
}

bool SessionProxyOutputs::Running() const
{
  return InformationInt(this->Source, "RunningInfo") != 0;
}

int SessionProxyOutputs::Cue() const
{
  return InformationInt(this->Source, "Cue");
}

std::string SessionProxyOutputs::LastError() const
{
  this->Source->UpdatePropertyInformation(this->Source->GetProperty("LastError"));
  const char* text = vtkSMPropertyHelper(this->Source, "LastError").GetAsString();
  return text ? text : "";
}

void SessionProxyOutputs::Fetch()
{
  this->Source->UpdatePipeline();
  this->StatusTable = vtkTable::SafeDownCast(this->Deliver(2, VTK_TABLE));
  this->MotionTable = vtkTable::SafeDownCast(this->Deliver(1, VTK_TABLE));
  // The mosaic (megabytes) only when the status counts a new one.
  const long version = static_cast<long>(StatusNumber(this->StatusTable, "mosaic_version", -1.0));
  this->MosaicChanged = version != this->MosaicVersion;
  if (this->MosaicChanged)
  {
    this->MosaicVersion = version;
    this->MosaicImage = vtkImageData::SafeDownCast(this->Deliver(4, VTK_IMAGE_DATA));
  }
}
