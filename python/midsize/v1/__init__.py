"""The generated midsize.v1 messages (protoc --python_out, at build time)."""
