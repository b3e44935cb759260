"""The subcommands of the ``hexiso`` command line, one module each."""
