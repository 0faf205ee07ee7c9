# The pure-Python client (client/python/README.md): standard library only,
# NumPy when present.  Installed into the dist-packages folder of the
# python3 meson runs on (Debian's /usr/bin/python3): with the default
# prefix /usr/local/lib/python3/dist-packages, with --prefix /usr
# /usr/lib/python3/dist-packages, both on Debian python3's path.
py_installation = import('python').find_installation(pure : true)
py_installation.install_sources(
  files('hertzchain/__init__.py', 'hertzchain/client.py',
        'hertzchain/config.py'),
  subdir : 'hertzchain')
hc_python_src_dir = meson.current_source_dir()
