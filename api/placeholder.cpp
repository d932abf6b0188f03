// Placeholder so the library has a source before the api module lands; delete when real sources exist.
