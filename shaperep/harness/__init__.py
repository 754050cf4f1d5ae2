"""Harness: run requests, jobs, score rows, tables, figures and regression — what the CLI and
the workflow call. The only layer that knows about the method registry and conventions."""
