"""Builds the optional native CPU rasterizer; the pure-torch path is the fallback when it fails to build."""
from pybind11.setup_helpers import Pybind11Extension, build_ext
from setuptools import setup

ext = Pybind11Extension(
    "mapper.slam._raster_native_ext",
    ["native/raster.cpp"],
    cxx_std=17,
    extra_compile_args=["-O3", "-fopenmp", "-fno-math-errno"],
    extra_link_args=["-fopenmp"],
)
ext.optional = True

setup(ext_modules=[ext], cmdclass={"build_ext": build_ext})
