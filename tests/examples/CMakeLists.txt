# Example client test (placeholder).
