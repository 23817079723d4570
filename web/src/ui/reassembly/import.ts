// Opening fragments on the reassembly page: the "Open fragments…" file input (several files)
// and a drop of files or whole folders anywhere on the page (DataTransfer items; a folder is
// read through `webkitGetAsEntry`, recursively). Hands the files over; parsing is the page's.

/** The files of a dropped folder tree (entries read in batches until the reader is empty). */
async function filesOf(entry: FileSystemEntry): Promise<File[]> {
  if (entry.isFile) {
    return new Promise((resolve) => (entry as FileSystemFileEntry).file((f) => resolve([f]), () => resolve([])));
  }
  if (!entry.isDirectory) return [];
  const reader = (entry as FileSystemDirectoryEntry).createReader();
  const all: File[] = [];
  for (;;) {
    const batch = await new Promise<FileSystemEntry[]>((resolve) => reader.readEntries(resolve, () => resolve([])));
    if (batch.length === 0) break;
    for (const e of batch) all.push(...(await filesOf(e)));
  }
  return all;
}

/** The files of a drop: folders expanded, in name order within each. */
export async function droppedFiles(data: DataTransfer): Promise<File[]> {
  const entries = Array.from(data.items ?? [])
    .filter((i) => i.kind === 'file')
    .map((i) => i.webkitGetAsEntry?.() ?? null);
  if (entries.length === 0 || entries.some((e) => e === null)) return Array.from(data.files ?? []);
  const out: File[] = [];
  for (const e of entries as FileSystemEntry[]) out.push(...(await filesOf(e)).sort((a, b) => a.name.localeCompare(b.name, 'en', { numeric: true })));
  return out;
}

/** Calls `open` with the files chosen in `input` or dropped on the page. */
export function mountFragmentImport(input: HTMLInputElement, open: (files: File[]) => void): () => void {
  const onChange = () => {
    const files = Array.from(input.files ?? []);
    input.value = '';
    if (files.length > 0) open(files);
  };
  const hasFiles = (e: DragEvent) => Array.from(e.dataTransfer?.types ?? []).includes('Files');
  const onOver = (e: DragEvent) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    if (e.dataTransfer) e.dataTransfer.dropEffect = 'copy';
  };
  const onDrop = (e: DragEvent) => {
    if (!e.dataTransfer || !hasFiles(e)) return;
    e.preventDefault();
    // the items are only readable during the event: take the entries now
    void droppedFiles(e.dataTransfer).then((files) => files.length > 0 && open(files));
  };
  input.addEventListener('change', onChange);
  window.addEventListener('dragenter', onOver);
  window.addEventListener('dragover', onOver);
  window.addEventListener('drop', onDrop);
  return () => {
    input.removeEventListener('change', onChange);
    window.removeEventListener('dragenter', onOver);
    window.removeEventListener('dragover', onOver);
    window.removeEventListener('drop', onDrop);
  };
}
