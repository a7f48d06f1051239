"""Builds the optional native CPU rasterizer; the pure-torch path is the fallback when it fails to build."""
from pybind11.setup_helpers import Pybind11Extension, build_ext
from setuptools import setup

ext = Pybind11Extension(
    "splatraster._native_ext",
    ["native/raster.cpp"],
    depends=["native/raster_tiles.inc"],
    cxx_std=17,
    # -ffp-contract=off: the compiler fuses nothing by itself; the AVX2 kernels use FMA only where the source says
    # (native/raster_tiles.inc), identically in forward and backward. -Wno-psabi: the vector helpers are
    # force-inlined, so the AVX-argument ABI note is moot.
    extra_compile_args=["-O3", "-fopenmp", "-fno-math-errno", "-ffp-contract=off", "-Wno-psabi"],
    extra_link_args=["-fopenmp"],
)
ext.optional = True

setup(ext_modules=[ext], cmdclass={"build_ext": build_ext})
