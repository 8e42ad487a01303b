"""The build of railvib's one C extension; everything else is in pyproject.toml.

``railvib.analysis._operand_kernel`` is optional: without a C compiler the install goes on and the
modal FRF takes its numpy path (docs/develop.md, "Compiled code").
"""

from setuptools import Extension, setup

setup(ext_modules=[Extension("railvib.analysis._operand_kernel", ["src/railvib/analysis/_operand_kernel.c"],
                             optional=True)])
