"""The default avatar: built from CC0 MakeHuman/MPFB2 data (PyPI wheel `anny`), and its skeleton."""
