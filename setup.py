"""Build of the optional compiled core of ``"ali"`` (``pathstop._ali_c``).

Everything else is in pyproject.toml. The extension is optional: without a C compiler the
package installs as pure Python and ``"ali"`` runs :class:`pathstop.methods.ali.Ali`.
``-ffp-contract=off`` keeps the compiler from fusing ``a * b + c`` into one rounding, which
would change the bits that must equal the Python reference.
"""

from setuptools import Extension, setup

setup(
    ext_modules=[
        Extension(
            "pathstop._ali_c",
            ["src/pathstop/_ali_c.c"],
            optional=True,
            extra_compile_args=["-O2", "-ffp-contract=off", "-std=c99"],
        )
    ]
)
