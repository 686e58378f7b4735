// The sistema page's strings (see catalogue.js).

export default {
};
