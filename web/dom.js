// The page's one DOM helper: the element of an id in index.html.
export const $ = (id) => document.getElementById(id);
