// The page's elements by id, for every module of the page.

/**
 * The element of index.html with id `id`. Typed loosely (`any`): each is the input, select,
 * canvas or box that index.html makes it, which its module uses as such.
 *
 * @param {string} id
 * @returns {any}
 */
export const $ = (id) => document.getElementById(id);
