"""Builds the optional native extensions: the CPU rasterizer (pure torch is its fallback) and the dense RGB-D
alignment kernels (the numpy reference in mapper/slam/_align.py is theirs). Either may fail to build (no compiler):
the install still works, on the fallbacks."""
from pybind11.setup_helpers import Pybind11Extension, build_ext
from setuptools import setup

raster = Pybind11Extension(
    "splatraster._native_ext",
    ["native/raster.cpp"],
    depends=["native/raster_tiles.inc"],
    cxx_std=17,
    # -ffp-contract=off: the compiler fuses nothing by itself; the AVX2 kernels use FMA only where the source says
    # (native/raster_tiles.inc), identically in forward and backward. -Wno-psabi: the vector helpers are
    # force-inlined, so the AVX-argument ABI note is moot. -fno-wrapv undoes Python's -fwrapv (no code here relies
    # on signed overflow wrapping; it kept GCC from simplifying int index arithmetic): fwd+bwd 9.1 -> 8.1 ms at
    # 160x120 / 20k Gaussians, one thread; bit-identical results (integer flags only).
    extra_compile_args=["-O3", "-fopenmp", "-fno-math-errno", "-ffp-contract=off", "-Wno-psabi", "-fno-wrapv"],
    extra_link_args=["-fopenmp"],
)
raster.optional = True

align = Pybind11Extension(
    "mapper.slam._align_native_ext",
    ["native/align.cpp"],
    cxx_std=17,
    # -ffp-contract=off: no fused multiply-adds, so each pixel's float64 arithmetic is the numpy reference's.
    # -fopenmp-simd: the `omp simd` sums only; the kernels run on one thread, no OpenMP runtime is linked.
    # -fno-wrapv: as for the rasterizer.
    extra_compile_args=["-O3", "-fopenmp-simd", "-fno-math-errno", "-ffp-contract=off", "-fno-wrapv"],
)
align.optional = True

ssim = Pybind11Extension(
    "mapper.slam._ssim_native_ext",
    ["native/ssim.cpp"],
    depends=["native/ssim_kernels.inc"],
    cxx_std=17,
    # No FMA (the AVX2 and SSE2 copies of native/ssim_kernels.inc then round alike). -fno-wrapv undoes Python's -fwrapv: with wrapping int
    # indices GCC no longer vectorised the blur's tap sums well (2.6 -> 7.5 ms for nine 320x240 planes).
    extra_compile_args=["-O3", "-fno-math-errno", "-ffp-contract=off", "-fno-wrapv"],
)
ssim.optional = True

setup(ext_modules=[raster, align, ssim], cmdclass={"build_ext": build_ext})
