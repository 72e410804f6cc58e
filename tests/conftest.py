import os

import pytest
import warp as wp

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
wp.init()

DEVICES = ["cpu"] + (["cuda:0"] if wp.get_cuda_device_count() > 0 else [])


@pytest.fixture(params=DEVICES)
def device(request):
    return request.param
