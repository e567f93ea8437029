"""Everything that touches the file system: case files, presets, writers."""
