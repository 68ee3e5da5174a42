"""Shared pieces of NeuroGlow's test, demo and benchmark scripts (plain Python: usable from
Debian's python3 and from pvbatch/pvpython alike).

- simulated_motor_activity: the activity map the demo, the tests and the benchmarks glow
  with: `neuroglow simulate`'s truth over the precentral gyri on its EPI grid, scaled to a
  typical canonical correlation of 0.6 (the full 1.0 saturates to white), and its fMRI->T1
  matrix.
- black_background: a ParaView render view on black, whatever the colour palette.
- import_preset, apply_neuroglow_presets (ParaView only): NeuroGlow's T1 and emission
  presets, imported once, on the "intensity" and "NeuroGlowEmission" transfer functions.
"""
import os
import subprocess


def simulated_motor_activity(neuroglow, data, work, scale=0.6):
    """Returns (activity NIfTI path, fMRI->T1 matrix file, the matrix as 16 numbers)."""
    import nibabel
    import numpy
    subprocess.run([neuroglow, "simulate", "--t1", os.path.join(data, "ch2.nii.gz"), "--atlas",
                    os.path.join(data, "aal.nii.gz"), "--labels", "Precentral_L,Precentral_R", "--volumes", "2",
                    "--out", work], check=True, capture_output=True)
    truth = nibabel.load(os.path.join(work, "truth", "activation.nii.gz"))
    activity = os.path.join(work, "activity.nii.gz")
    nibabel.save(nibabel.Nifti1Image((scale * truth.get_fdata()).astype(numpy.float32), truth.affine), activity)
    xfm = os.path.join(work, "truth", "fmri_to_t1.txt")
    matrix = [float(v) for v in open(xfm).read().split()]
    return activity, xfm, matrix


def black_background(view):
    view.Background = [0.0, 0.0, 0.0]
    try:
        view.UseColorPaletteForBackground = 0  # ParaView 5.11 otherwise paints the palette's
    except AttributeError:
        pass


def import_preset(presets, file_name, name):
    """Imports a NeuroGlow preset from the folder `presets` unless ParaView has it already
    (from this run or the user's settings): importing it again makes ParaView warn that it
    cannot find a unique name."""
    from paraview import servermanager
    from paraview.simple import ImportPresets
    if not servermanager.vtkSMTransferFunctionPresets.GetInstance().HasPreset(name):
        ImportPresets(os.path.join(presets, file_name))


def apply_neuroglow_presets(presets, emission=True):
    """The T1 preset on the "intensity" colour and opacity functions and, with `emission`, the
    emission preset on "NeuroGlowEmission"; returns that emission colour function (or None).
    False in ApplyPreset: the presets' own scalar positions (absolute T1 intensities and
    activity values), as the CLI reads them."""
    from paraview.simple import GetColorTransferFunction, GetOpacityTransferFunction
    import_preset(presets, "T1Brain.json", "NeuroGlow T1 Brain")
    GetColorTransferFunction("intensity").ApplyPreset("NeuroGlow T1 Brain", False)
    GetOpacityTransferFunction("intensity").ApplyPreset("NeuroGlow T1 Brain", False)
    if not emission:
        return None
    import_preset(presets, "EmissionRamp.json", "NeuroGlow Emission")
    lut = GetColorTransferFunction("NeuroGlowEmission")
    lut.ApplyPreset("NeuroGlow Emission", False)
    GetOpacityTransferFunction("NeuroGlowEmission").ApplyPreset("NeuroGlow Emission", False)
    return lut
