// Saving bytes the page made as a file: a Blob behind a temporary link, clicked.

/** Offers `data` (bytes or text) as a download named `name`, of MIME type `type`. */
export function downloadFile(data, name, type) {
  const a = document.createElement('a');
  a.href = URL.createObjectURL(new Blob([data], { type }));
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10_000);
}
