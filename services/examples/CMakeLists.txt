# Example client apps (placeholder).
