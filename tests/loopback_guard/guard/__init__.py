"""The loopback guard's parts; loopback_guard.py (next to this folder) is the command."""

