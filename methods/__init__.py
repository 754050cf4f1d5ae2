"""Metric plug-ins, installed as ``shaperep.methods``: every module here defines one ``METHOD``.

To add a metric, drop a file here (see README, "Adding a metric"); nothing else changes.
Discovery is :mod:`shaperep.registry`.
"""
