// Share links: `/s/{id}` views a scene, `/s/{id}#edit={editKey}` edits it. The key travels in
// the URL fragment, which browsers never send to the server (so it never reaches a log); the
// client sends it as `Authorization: Bearer` on writes.

export interface SceneLink {
  id: string;
  /** Present in an edit link. */
  editKey: string | null;
}

const ID = /^[A-Za-z0-9_-]{1,64}$/;

/** The scene a page URL names, or null when it is not a share link. */
export function parseSceneLink(pathname: string, hash: string): SceneLink | null {
  const m = /^\/s\/([^/]+)\/?$/.exec(pathname);
  if (!m || !ID.test(m[1])) return null;
  const params = new URLSearchParams(hash.startsWith('#') ? hash.slice(1) : hash);
  const key = params.get('edit');
  return { id: m[1], editKey: key && /^[A-Za-z0-9_-]{16,128}$/.test(key) ? key : null };
}

export function viewPath(id: string): string {
  return `/s/${encodeURIComponent(id)}`;
}

export function editPath(id: string, editKey: string): string {
  return `${viewPath(id)}#edit=${encodeURIComponent(editKey)}`;
}

export function viewLink(origin: string, id: string): string {
  return origin + viewPath(id);
}

export function editLink(origin: string, id: string, editKey: string): string {
  return origin + editPath(id, editKey);
}
