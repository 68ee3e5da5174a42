// neuroglow t1 PATH --out FILE: the subject's T1 as every --t1 reads it (NIfTI, a DICOM
// series folder, an enhanced DICOM file), written as NIfTI: to check a DICOM series' geometry
// and voxels against another converter (dcm2niix), or to convert it once for other tools.
#include "Commands.h"

#include "AnatomyReader.h"
#include "NiftiIO.h"

#include <iostream>
#include <memory>

namespace neuroglow::cli
{
namespace
{
struct T1Options
{
  std::string t1, out;
};

void RunT1(const T1Options& o)
{
  const Volume t1 = ReadAnatomy(o.t1);
  WriteNifti(o.out, t1); // float32: the voxels after DICOM rescaling, exactly
  const Geometry& g = t1.GetGeometry();
  std::cout << "t1: " << g.dims[0] << "x" << g.dims[1] << "x" << g.dims[2] << " voxels of " << g.spacing[0] << "x"
            << g.spacing[1] << "x" << g.spacing[2] << " mm written to " << o.out << "\n";
}
} // namespace

void AddT1Command(CLI::App& app)
{
  auto* cmd = app.add_subcommand("t1", "Read the subject's T1 as --t1 does (NIfTI or DICOM) and write it as NIfTI");
  auto o = std::make_shared<T1Options>();
  cmd->add_option("T1", o->t1, "the subject's T1: NIfTI, or a DICOM series folder")->required();
  cmd->add_option("--out", o->out, "NIfTI file to write (.nii or .nii.gz), float32, RAS mm")->required();
  cmd->callback([o] { RunT1(*o); });
}

} // namespace neuroglow::cli
