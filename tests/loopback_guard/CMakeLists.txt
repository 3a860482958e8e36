# Loopback guard fixture (placeholder).
