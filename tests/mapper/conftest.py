"""Fixtures shared by the mapper tests."""
import pytest
import torch


@pytest.fixture(scope="module")
def one_torch_thread():
    # The test machine's cores are shared: one torch thread avoids OpenMP oversubscription (10x slowdowns).
    old = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(old)
