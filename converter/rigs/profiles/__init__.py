"""Built-in rig profiles (JSON package data): one file per rig, roles -> that rig's bone names."""
