"""The `cassl` subcommands: each module has add_arguments(parser) and run(args) -> exit code."""
