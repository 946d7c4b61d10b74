// The REST client of the console: the operator token (sessionStorage), JSON requests
// with `Authorization: Bearer`, and errors turned into sentences for the operator.

const TOKEN_KEY = "etiquette.operatorToken";

export function getToken() {
  return sessionStorage.getItem(TOKEN_KEY);
}

export function setToken(token) {
  if (token) sessionStorage.setItem(TOKEN_KEY, token);
  else sessionStorage.removeItem(TOKEN_KEY);
}

const STATUS_WORDS = {
  0: "no answer from the server",
  400: "bad request",
  401: "sign-in needed",
  403: "refused",
  404: "not found",
  409: "conflict",
  422: "refused",
  500: "server error",
  503: "unavailable",
};

export class ApiError extends Error {
  constructor(status, detail, what) {
    super(detail);
    this.status = status;
    this.detail = detail;
    this.what = what;
  }

  /** "what: refused (422): the reason" */
  get words() {
    const kind = STATUS_WORDS[this.status] || `HTTP ${this.status}`;
    const code = this.status ? ` (${this.status})` : "";
    return `${this.what}: ${kind}${code}: ${this.detail}`;
  }
}

/** FastAPI's `detail`: a string, or a list of validation errors {loc, msg}. */
export function describeDetail(detail) {
  if (detail == null) return "no reason given";
  if (typeof detail === "string") return detail;
  if (Array.isArray(detail)) {
    return detail
      .map((e) => {
        const loc = (e.loc || []).filter((p) => p !== "body").join(".");
        return loc ? `${loc}: ${e.msg}` : String(e.msg);
      })
      .join("; ");
  }
  return JSON.stringify(detail);
}

function headers(extra = {}, token = getToken()) {
  const h = { Accept: "application/json", ...extra };
  if (token) h.Authorization = `Bearer ${token}`;
  return h;
}

/**
 * A request to the API; resolves to the parsed JSON (or the Response when `raw`), throws
 * an ApiError whose `words` say what failed and why.
 */
export async function api(path, { method = "GET", body, raw = false, what, token } = {}) {
  const label = what || `${method} ${path.split("?")[0]}`;
  const init = { method, headers: headers({}, token === undefined ? getToken() : token) };
  if (body !== undefined) {
    init.headers["Content-Type"] = "application/json";
    init.body = JSON.stringify(body);
  }
  let response;
  try {
    response = await fetch(path, init);
  } catch (err) {
    throw new ApiError(0, `the server cannot be reached (${err.message})`, label);
  }
  if (!response.ok) {
    let detail = response.statusText || "no reason given";
    try {
      const text = await response.text();
      try {
        detail = describeDetail(JSON.parse(text).detail);
      } catch {
        if (text) detail = text.slice(0, 300);
      }
    } catch {
      // the body could not be read: keep the status text
    }
    throw new ApiError(response.status, detail, label);
  }
  if (raw) return response;
  if (response.status === 204) return null;
  const type = response.headers.get("content-type") || "";
  return type.includes("json") ? response.json() : response.text();
}

/** An object URL for a binary resource read with the token (images, exports). */
export async function blobUrl(path, what) {
  const response = await api(path, { raw: true, what });
  return URL.createObjectURL(await response.blob());
}

/** Save a resource read with the token as a file. */
export async function download(path, filename, what) {
  const url = await blobUrl(path, what);
  const a = document.createElement("a");
  a.href = url;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** ws:// or wss:// URL of an API socket on this host, with the token in the query. */
export function wsUrl(path) {
  const proto = location.protocol === "https:" ? "wss:" : "ws:";
  const token = getToken();
  const query = token ? `?token=${encodeURIComponent(token)}` : "";
  return `${proto}//${location.host}${path}${query}`;
}
