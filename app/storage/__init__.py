"""Persistence: the records the nav service emits, the batching writer, images, exports."""
