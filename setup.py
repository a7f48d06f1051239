"""Builds the optional native CPU rasterizer; the pure-torch path is the fallback when it fails to build."""
from pybind11.setup_helpers import Pybind11Extension, build_ext
from setuptools import setup

ext = Pybind11Extension(
    "mapper.slam._raster_native_ext",
    ["native/raster.cpp"],
    depends=["native/raster_tiles.inc"],
    cxx_std=17,
    # -ffp-contract=off: no FMA contraction, so the avx2 and default clones (and forward vs backward) round alike.
    # -Wno-psabi: the vector helpers are force-inlined (native/raster.cpp), so the AVX-argument ABI note is moot.
    extra_compile_args=["-O3", "-fopenmp", "-fno-math-errno", "-ffp-contract=off", "-Wno-psabi"],
    extra_link_args=["-fopenmp"],
)
ext.optional = True

setup(ext_modules=[ext], cmdclass={"build_ext": build_ext})
