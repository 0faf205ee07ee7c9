# hertzchain — the Python client of a hertzchaind server.
# Copyright (C) 2026 The hertzchain authors. GPL-3.0-or-later.
"""Talk to a hertzchaind server from Python or Jupyter.

    import hertzchain
    c = hertzchain.Client("http://127.0.0.1:8080")     # token found as the CLI does
    job = c.submit({"chain": {"n": 38}, "t_end_us": 20000}, progress=True)
    s = c.series(job["id"])           # NumPy structured array (lists without NumPy)
    s["t_us"], s["kinetic_j"]

Standard library only; NumPy is used when it can be imported (streams then
come as .npy, read straight into the array), and without it the same data
comes as a dict of lists.  Errors are HertzchainError with .status (the
HTTP status), .code (the API's code), .path (the JSON pointer or the
parameter at fault) and .message.
"""
from .client import Client, HertzchainError, JobFailed, have_numpy

__all__ = ["Client", "HertzchainError", "JobFailed", "have_numpy"]
__version__ = "0.1.0"
