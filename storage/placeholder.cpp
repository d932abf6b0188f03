// Placeholder so the library has a source before the storage module lands; delete when real sources exist.
