// Placeholder so the library has a source until the runtime lands; delete when it does.
