"""The commands of ``diskxval`` that have no workflow module of their own, one module each.

Each module has ``register(sub, common)`` (add the sub-parser, :func:`workflows.args.common` as
``common``) and the ``cmd_*`` function it runs; :data:`workflows.cli.COMMAND_MODULES` lists them
with the commands that live beside their workflow (``sweep``, ``export``, ``correlate``, ``fit``).
"""
