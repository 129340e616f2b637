// Gathering files from a drop or a file picker: plain files are taken as given (a bad one gets
// its own message), folders contribute their *.ply files, recursively. Each file keeps its
// relative path as its name, so frames in different folders stay apart.

const isPly = (name) => /\.ply$/i.test(name);

/** Files chosen with an <input type=file> (with or without webkitdirectory). */
export function fromInput(input) {
  const files = [...input.files];
  const folder = input.hasAttribute('webkitdirectory');
  return files
    .map((file) => ({ name: file.webkitRelativePath || file.name, file }))
    .filter(({ name }) => !folder || isPly(name));
}

/**
 * Files in a drop. Entries must be taken while the drop event is dispatched (the list empties
 * afterwards), so call this synchronously from the handler; the folder walk itself is async.
 */
export function fromDrop(dataTransfer) {
  const entries = [...(dataTransfer.items || [])]
    .filter((item) => item.kind === 'file')
    .map((item) => item.webkitGetAsEntry?.())
    .filter(Boolean);
  if (entries.length === 0) {
    const files = [...(dataTransfer.files || [])].map((file) => ({ name: file.name, file }));
    return Promise.resolve(files);
  }
  return Promise.all(entries.map((entry) => walk(entry, true))).then((lists) => lists.flat());
}

async function walk(entry, topLevel) {
  if (entry.isFile) {
    if (!topLevel && !isPly(entry.name)) return [];
    const file = await new Promise((ok, fail) => entry.file(ok, fail));
    return [{ name: entry.fullPath.replace(/^\//, '') || file.name, file }];
  }
  if (!entry.isDirectory) return [];
  const reader = entry.createReader();
  const children = [];
  // readEntries hands out a batch per call until it returns an empty one.
  for (;;) {
    const batch = await new Promise((ok, fail) => reader.readEntries(ok, fail));
    if (batch.length === 0) break;
    children.push(...batch);
  }
  const lists = await Promise.all(children.map((child) => walk(child, false)));
  return lists.flat();
}
