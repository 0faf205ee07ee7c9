# tests/python — the Python client (client/python) against the real daemon:
# every method, the error mapping, NumPy arrays equal to the CSV, and the
# same tests once more with NumPy made unimportable (the list fallback).
if python3.found()
  foreach v : [['python_client', []], ['python_client_no_numpy', ['--no-numpy']]]
    test(v[0], python3,
      args : [files('test_python_client.py'), hertzchaind,
              hc_python_src_dir] + v[1],
      suite : 'python', timeout : 300, is_parallel : false)
  endforeach
endif
