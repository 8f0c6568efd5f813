#include "humanfit/spectral/eigenpairs.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SparseCholesky>
#include <Spectra/MatOp/SparseSymMatProd.h>
#include <Spectra/SymGEigsShiftSolver.h>
#include <algorithm>
#include <chrono>
#include <numeric>
#include <sstream>

#include "humanfit/core/error.h"

namespace humanfit {
namespace {

// y = (L - sigma M)^-1 x by a SimplicialLDLT factorisation: the OpType interface of
// Spectra's SymGEigsShiftSolver in ShiftInvert mode. One object serves every shift of a
// solve: the fill-reducing ordering and elimination tree depend only on the sparsity
// pattern, the same for every sigma, so they are computed once and each new shift costs a
// numeric factorisation only (the same shift twice costs nothing).
class LdltShiftInvert {
 public:
  using Scalar = double;
  LdltShiftInvert(const SparseMatrix& laplacian, const SparseMatrix& mass) : laplacian_(laplacian), mass_(mass) {}
  Eigen::Index rows() const { return laplacian_.rows(); }
  Eigen::Index cols() const { return laplacian_.cols(); }
  void set_shift(double sigma) {
    if (factorised_ && sigma == sigma_) return;
    const SparseMatrix shifted = laplacian_ - sigma * mass_;
    if (!analysed_) {
      solver_.analyzePattern(shifted);
      analysed_ = true;
    }
    factorised_ = false;
    solver_.factorize(shifted);
    if (solver_.info() != Eigen::Success) {
      throw Error(
          "laplacianEigenpairs: the sparse LDL^T factorisation of L - sigma M (sigma = " + std::to_string(sigma) +
          ") failed: L must be symmetric positive semi-definite and M "
          "positive definite (check for NaN coordinates or a Laplacian with the wrong sign)");
    }
    factorised_ = true;
    sigma_ = sigma;
  }
  // Sylvester's law of inertia: L - sigma M = P^T L D L^T P with M positive definite has
  // as many negative pivots in D as the pencil (L, M) has eigenvalues below sigma.
  Eigen::Index eigenvaluesBelowShift() const { return (solver_.vectorD().array() < 0.0).count(); }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<const Eigen::VectorXd> x(x_in, rows());
    Eigen::Map<Eigen::VectorXd> y(y_out, rows());
    y.noalias() = solver_.solve(x);
  }

 private:
  const SparseMatrix& laplacian_;
  const SparseMatrix& mass_;
  Eigen::SimplicialLDLT<SparseMatrix> solver_;
  bool analysed_ = false, factorised_ = false;
  double sigma_ = 0.0;
};

double l1Norm(const SparseMatrix& matrix) {
  double norm = 0;
  for (int column = 0; column < matrix.outerSize(); ++column) {
    double sum = 0;
    for (SparseMatrix::InnerIterator it(matrix, column); it; ++it) sum += std::abs(it.value());
    norm = std::max(norm, sum);
  }
  return norm;
}

}  // namespace

std::string EigenpairSummary::oneLine() const {
  std::ostringstream out;
  out << count << " eigenpairs in " << seconds << " s (" << slices << (slices == 1 ? " run, " : " runs, ") << iterations
      << " restarts, " << operator_applications << " solves, first sigma " << shift << "), M-orthonormality error "
      << max_orthonormality_error << ", max relative residual " << max_relative_residual;
  return out.str();
}

double orthonormalityError(const Eigen::MatrixXd& eigenvectors, const SparseMatrix& mass) {
  const Eigen::MatrixXd gram = eigenvectors.transpose() * (mass * eigenvectors);
  return (gram - Eigen::MatrixXd::Identity(gram.rows(), gram.cols())).cwiseAbs().maxCoeff();
}

double maxRelativeResidual(const Eigen::VectorXd& eigenvalues, const Eigen::MatrixXd& eigenvectors,
                           const SparseMatrix& laplacian, const SparseMatrix& mass) {
  const double scale = l1Norm(laplacian);
  const Eigen::MatrixXd residual = laplacian * eigenvectors - (mass * eigenvectors) * eigenvalues.asDiagonal();
  double worst = 0;
  for (int i = 0; i < eigenvectors.cols(); ++i) {
    worst = std::max(worst, residual.col(i).norm() / (scale * eigenvectors.col(i).norm()));
  }
  return worst;
}

namespace {

// The eigenpairs nearest one shift, ascending, from one Spectra shift-invert run.
struct ShiftedRun {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
  Eigen::Index below_shift = 0;  // eigenvalues of the pencil below sigma (inertia)
  int iterations = 0;
  int operations = 0;
};

// Sorts eigenpairs by ascending eigenvalue (stable: equal values keep their order).
void sortByEigenvalue(Eigen::VectorXd& values, Eigen::MatrixXd& vectors) {
  std::vector<int> order(values.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return values[a] < values[b]; });
  const Eigen::VectorXd sorted_values = values(order);
  const Eigen::MatrixXd sorted_vectors = vectors(Eigen::all, order);
  values = sorted_values;
  vectors = sorted_vectors;
}

ShiftedRun nearestEigenpairs(LdltShiftInvert& op, const SparseMatrix& mass, double sigma, int count,
                             const EigenpairOptions& options) {
  const int n = static_cast<int>(mass.rows());
  const int subspace = lanczosSubspaceSize(options.subspace_size, count, n);
  if (subspace <= count) {
    throw Error("laplacianEigenpairs: " + std::to_string(count) + " eigenpairs of a " + std::to_string(n) +
                "-vertex shape leave no room for the Lanczos subspace; ask for fewer than " + std::to_string(n - 1));
  }
  Spectra::SparseSymMatProd<double> mass_op(mass);
  Spectra::SymGEigsShiftSolver<LdltShiftInvert, Spectra::SparseSymMatProd<double>, Spectra::GEigsMode::ShiftInvert>
      solver(op, mass_op, count, subspace, sigma);
  solver.init();
  // In shift-invert mode the wanted eigenvalues (nearest sigma) are the largest in magnitude
  // of the transformed operator.
  solver.compute(Spectra::SortRule::LargestMagn, options.max_iterations, options.tolerance,
                 Spectra::SortRule::SmallestAlge);
  if (solver.info() != Spectra::CompInfo::Successful) {
    throw Error("laplacianEigenpairs: Spectra did not converge to " + std::to_string(count) + " eigenpairs within " +
                std::to_string(options.max_iterations) + " restarts (subspace " + std::to_string(subspace) +
                ", tolerance " + std::to_string(options.tolerance) + ", shift " + std::to_string(sigma) +
                "); try a larger EigenpairOptions::subspace_size or "
                "max_iterations, a looser tolerance, or clean the mesh (tiny disconnected pieces create "
                "many near-zero eigenvalues)");
  }
  ShiftedRun run;
  run.values = solver.eigenvalues();
  run.vectors = solver.eigenvectors();
  sortByEigenvalue(run.values, run.vectors);
  run.below_shift = op.eigenvaluesBelowShift();
  run.iterations = static_cast<int>(solver.num_iterations());
  run.operations = static_cast<int>(solver.num_operations());
  return run;
}

// Relative gap between consecutive eigenvalues above which they count as distinct, for
// slice seams and numbering checks (eigenvectors from different runs are orthogonal to
// about the residual over the gap).
constexpr double kDistinctGap = 1e-3;

// Whether consecutive eigenvalues below <= above are distinct in that sense.
bool distinct(double below, double above) { return above - below >= kDistinctGap * std::abs(above); }

// Where one slice hands over to the next: scanning down from the highest eigenvalue found,
// the first index s (>= lowest) with lambda_s - lambda_(s-1) >= kDistinctGap lambda_s, else the
// widest relative gap seen. Pairs from s up then all come from the next run, so no
// (numerically) multiple eigenvalue is split between two runs, whose eigenvectors for it
// would be unrelated bases of the same eigenspace rather than orthogonal ones.
int sliceSeam(const std::vector<double>& values, int lowest) {
  const int found = static_cast<int>(values.size());
  int widest_at = found - 1;
  double widest = -1.0;
  for (int index = found - 1; index >= std::max(lowest, 1); --index) {
    const double gap = (values[index] - values[index - 1]) / std::max(std::abs(values[index]), 1e-300);
    if (gap >= kDistinctGap) return index;
    if (gap > widest) widest = gap, widest_at = index;
  }
  return widest_at;
}

// Number of eigenvalues of the pencil (L, M) below sigma, from one factorisation.
Eigen::Index eigenvaluesBelow(LdltShiftInvert& op, double sigma) {
  op.set_shift(sigma);
  return op.eigenvaluesBelowShift();
}

// The shift of the run after the seam. A run of `wanted` pairs nearest sigma covers about
// the indices N(sigma) -+ wanted / 2 (N: eigenvalues below sigma), so it reaches below the
// seam if N(sigma) <= seam - 1 + wanted / 2, and goes furthest if N is near that bound.
// Eigenvalue clusters make N a staircase, so: a first guess from Weyl's law for surfaces
// (N(lambda) grows linearly; from the highest eigenvalue found, values.back()), then
// bisection on the exact count (a factorisation each, cheap beside a Lanczos run) until
// N lands in [seam - 1 + wanted / 4, seam - 1 + (wanted - margin) / 2]. Returns the best
// shift seen; the caller checks the run it gives.
double shiftAfterSeam(LdltShiftInvert& op, const std::vector<double>& values, int seam, int wanted, int margin) {
  const double band_high = seam - 1 + 0.5 * wanted - 0.5 * margin;
  const double band_low = std::min(seam - 1 + 0.25 * wanted, band_high - 1.0);
  const double known_index = static_cast<double>(values.size()) - 0.5, known_value = values.back();
  double low = values[seam - 1], high = -1.0;  // high < 0: no upper bracket yet
  double sigma = known_value * (0.5 * (band_low + band_high) + 0.5) / known_index;
  double best = values[seam - 1] * (1.0 + 1e-6);  // always safe: centres the run on the seam
  for (int step = 0; step < 5; ++step) {
    const double below = static_cast<double>(eigenvaluesBelow(op, sigma));
    if (below >= band_low && below <= band_high) return sigma;
    if (below > band_high) {
      high = sigma;
    } else {
      low = sigma;
      if (below >= seam) best = sigma;
    }
    sigma = high > 0 ? 0.5 * (low + high) : 2.0 * sigma - values[seam - 1];
  }
  return best;
}

// Whether run pair i is spectrum pair from + i for every pair from the seam up to
// taken_end. Below the seam: the run's values must equal those found at the same numbers;
// if that overlap holds a distinct gap, a shifted numbering could not match, otherwise the
// pencil must have exactly `seam` eigenvalues below the seam's gap. Under the top (checked
// for the last slice; earlier ones are checked by the next slice's overlap): as many
// eigenvalues below the gap under the top taken cluster as the numbering says. (That
// cluster may be cut by taken_end or by the run's size: its pairs are still eigenpairs of
// that eigenvalue, mutually orthogonal.) Each count costs a factorisation.
bool verifiedNumbering(LdltShiftInvert& op, const std::vector<double>& found, const ShiftedRun& run, int from, int seam,
                       int taken_end, bool last_slice) {
  bool overlap_has_gap = false;
  for (int index = std::max(from, 0); index < seam; ++index) {
    const double expected = found[index], value = run.values[index - from];
    if (std::abs(value - expected) > 1e-7 * std::max(std::abs(expected), 1e-6 * std::abs(found.back()))) return false;
    if (index > from && distinct(found[index - 1], found[index])) overlap_has_gap = true;
  }
  if (!overlap_has_gap) {
    const double seam_gap = 0.5 * (found[seam - 1] + found[seam]);
    if (eigenvaluesBelow(op, seam_gap) != seam) return false;
    if ((run.values.array() < seam_gap).count() != seam - from) return false;
  }
  if (!last_slice) return true;
  int top = taken_end - 1 - from;
  while (top > seam - from && !distinct(run.values[top - 1], run.values[top])) --top;
  if (top <= seam - from) return true;  // one cluster from the seam up: the seam's check suffices
  const double top_gap = 0.5 * (run.values[top - 1] + run.values[top]);
  return eigenvaluesBelow(op, top_gap) == from + top;
}

// Rayleigh-Ritz on pairs [first, end) (both sides of a seam): the pairs of two runs for
// nearly equal eigenvalues are accurate but not quite M-orthogonal to each other (about
// the residual over the gap), so their span is M-orthonormalised (Cholesky of the Gram
// matrix) and L is diagonalised on it; the Ritz pairs replace them, sorted.
void rayleighRitz(const SparseMatrix& laplacian, const SparseMatrix& mass, int first, int end, Eigen::VectorXd& values,
                  Eigen::MatrixXd& vectors) {
  const int size = end - first;
  if (size < 2) return;
  const Eigen::MatrixXd block = vectors.middleCols(first, size);
  const Eigen::MatrixXd gram = block.transpose() * (mass * block);
  const Eigen::LLT<Eigen::MatrixXd> cholesky(gram);
  if (cholesky.info() != Eigen::Success) return;  // dependent vectors: leave them as they are
  const Eigen::MatrixXd basis = cholesky.matrixU().solve<Eigen::OnTheRight>(block);  // block R^-1
  const Eigen::MatrixXd projected = basis.transpose() * (laplacian * basis);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> ritz(0.5 * (projected + projected.transpose()));
  values.segment(first, size) = ritz.eigenvalues();
  vectors.middleCols(first, size) = basis * ritz.eigenvectors();
}

// Spectrum slicing: eigenpairs 0..count-1 from consecutive shift-invert runs of about
// slice_size pairs each. The Lanczos reorthogonalisation costs #V x subspace^2 per restart
// and the basis is #V x subspace doubles (96 MB for 30k vertices and 200 pairs), so two
// runs of 100 cost about half of one of 200 (docs/performance.md). Each later run
// starts at a seam below the highest pair found (sliceSeam), at a shift placed by counting
// (shiftAfterSeam); the inertia of its factorisation says which spectrum index each of its
// pairs has, so none is missed or counted twice, and the overlap with the pairs found and
// counts verify that numbering (verifiedNumbering). A run that fails the check is repeated once
// with more pairs, centred on the seam; then this throws. Finally a Rayleigh-Ritz step on
// the pairs around each seam (rayleighRitz) makes the vectors of nearly equal eigenvalues
// that came from two runs M-orthogonal.
struct Sliced {
  Eigen::VectorXd values;
  Eigen::MatrixXd vectors;
  int iterations = 0, operations = 0, slices = 0;
};

Sliced slicedEigenpairs(LdltShiftInvert& op, const SparseMatrix& laplacian, const SparseMatrix& mass,
                        double first_shift, const EigenpairOptions& options) {
  const int n = static_cast<int>(mass.rows());
  const int count = options.count;
  const int slice = options.slice_size;
  std::vector<double> values;
  std::vector<Eigen::VectorXd> vectors;
  Sliced result;
  auto count_run = [&](const ShiftedRun& run) {
    result.iterations += run.iterations;
    result.operations += run.operations;
    ++result.slices;
  };
  const ShiftedRun first = nearestEigenpairs(op, mass, first_shift, slice, options);
  count_run(first);
  for (int i = 0; i < slice; ++i) values.push_back(first.values[i]), vectors.push_back(first.vectors.col(i));
  int previous_seam = 0;
  std::vector<int> seams;
  while (static_cast<int>(values.size()) < count) {
    const int seam = sliceSeam(values, previous_seam + 1);
    const int margin = std::max(3, slice / 8);
    const int lowest = std::max(0, seam - 1 - margin);  // spectrum indices wanted
    // The last slice takes up to 1.5 slice_size pairs rather than leave a small one.
    const int span = count - seam <= slice + slice / 2 ? count - seam : slice;
    const int highest = std::min(n - 2, seam + span + margin);
    int wanted = highest - lowest + 1;
    double sigma = shiftAfterSeam(op, values, seam, wanted, margin);
    ShiftedRun run;
    int from = 0, taken_end = 0;
    for (int attempt = 0;; ++attempt) {
      run = nearestEigenpairs(op, mass, sigma, wanted, options);
      count_run(run);
      // Run pairs are numbered from the count below sigma, down for those below it and up
      // for those above; from is the number of run.values[0].
      from = static_cast<int>(run.below_shift) - static_cast<int>((run.values.array() < sigma).count());
      taken_end = std::min(count, from + wanted);
      // Lanczos can miss a copy of a multiple eigenvalue far from sigma, which would shift
      // the numbers.
      if (from <= seam - 1 && taken_end > seam &&
          verifiedNumbering(op, values, run, from, seam, taken_end, taken_end == count)) {
        break;
      }
      if (attempt == 1) {
        throw Error("laplacianEigenpairs: spectrum slicing could not number the eigenpairs after index " +
                    std::to_string(seam) + " (the run at shift " + std::to_string(sigma) + " covers indices " +
                    std::to_string(from) + " to " + std::to_string(from + wanted - 1) +
                    "); set EigenpairOptions::slice_size = 0 to compute all pairs in one run");
      }
      // Again, centred just above the pair below the seam (exactly on it, L - sigma M
      // would be singular) and with more pairs, so that the run surely reaches below it.
      sigma = values[seam - 1] * (1.0 + 1e-6);
      wanted = std::min(wanted + 2 * margin, n - 2);
    }
    values.resize(seam);
    vectors.resize(seam);
    for (int index = seam; index < taken_end; ++index) {
      values.push_back(run.values[index - from]);
      vectors.push_back(run.vectors.col(index - from));
    }
    previous_seam = seam;
    seams.push_back(seam);
  }
  values.resize(count);
  result.values = Eigen::Map<const Eigen::VectorXd>(values.data(), count);
  result.vectors.resize(n, count);
  for (int i = 0; i < count; ++i) result.vectors.col(i) = vectors[i];
  const int window = std::max(3, slice / 8);
  for (const int seam : seams) {
    // Around each seam, widened to whole clusters (pairs of one cluster may come from both runs).
    int first_index = std::max(0, seam - window), end = std::min(count, seam + window);
    const Eigen::VectorXd& v = result.values;
    while (first_index > 0 && !distinct(v[first_index - 1], v[first_index])) --first_index;
    while (end < count && !distinct(v[end - 1], v[end])) ++end;
    rayleighRitz(laplacian, mass, first_index, end, result.values, result.vectors);
  }
  // Ritz values can trade places with equal neighbours outside their window.
  sortByEigenvalue(result.values, result.vectors);
  return result;
}

}  // namespace

Eigenbasis laplacianEigenpairs(const SparseMatrix& laplacian, const SparseMatrix& mass,
                               const EigenpairOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const int n = static_cast<int>(laplacian.rows());
  if (laplacian.cols() != n || mass.rows() != n || mass.cols() != n) {
    throw Error("laplacianEigenpairs: L is " + std::to_string(laplacian.rows()) + "x" +
                std::to_string(laplacian.cols()) + " and M is " + std::to_string(mass.rows()) + "x" +
                std::to_string(mass.cols()) + "; both must be #V by #V");
  }
  validateEigenpairOptions(options);
  const int count = options.count;
  if (count >= n) {
    throw Error("laplacianEigenpairs: asked for " + std::to_string(count) + " eigenpairs of a " + std::to_string(n) +
                "-vertex shape; ask for 1 to " + std::to_string(n - 1));
  }
  double ratio_sum = 0;
  for (int v = 0; v < n; ++v) {
    const double m = mass.coeff(v, v);
    if (!(m > 0)) {
      throw Error("laplacianEigenpairs: vertex " + std::to_string(v) + " has mass " + std::to_string(m) +
                  ": it is referenced by no face (or only by degenerate faces); remove unreferenced "
                  "vertices before computing eigenpairs");
    }
    ratio_sum += laplacian.coeff(v, v) / m;
  }
  const double mean_ratio = ratio_sum / n;
  const double sigma = -options.relative_shift * (mean_ratio > 0 ? mean_ratio : 1.0);

  LdltShiftInvert op(laplacian, mass);
  Sliced solved;
  if (options.slice_size > 0 && count > options.slice_size + options.slice_size / 4) {
    solved = slicedEigenpairs(op, laplacian, mass, sigma, options);
  } else {
    ShiftedRun run = nearestEigenpairs(op, mass, sigma, count, options);
    solved.values = std::move(run.values);
    solved.vectors = std::move(run.vectors);
    solved.iterations = run.iterations;
    solved.operations = run.operations;
    solved.slices = 1;
  }

  Eigenbasis basis;
  basis.eigenvalues.resize(count);
  basis.eigenvectors.resize(n, count);
  for (int i = 0; i < count; ++i) {
    basis.eigenvalues[i] = solved.values[i];
    Eigen::VectorXd phi = solved.vectors.col(i);
    Eigen::Index largest = 0;
    phi.cwiseAbs().maxCoeff(&largest);
    if (phi[largest] < 0) phi = -phi;
    basis.eigenvectors.col(i) = phi;
  }
  basis.summary.count = count;
  basis.summary.iterations = solved.iterations;
  basis.summary.operator_applications = solved.operations;
  basis.summary.slices = solved.slices;
  basis.summary.shift = sigma;
  basis.summary.max_orthonormality_error = orthonormalityError(basis.eigenvectors, mass);
  basis.summary.max_relative_residual = maxRelativeResidual(basis.eigenvalues, basis.eigenvectors, laplacian, mass);
  basis.summary.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return basis;
}

int lanczosSubspaceSize(int requested, int count, int num_vertices) {
  const int subspace = requested > 0 ? requested : std::max(2 * count + 1, count + 32);
  return std::min(std::max(subspace, count + 2), num_vertices);
}

}  // namespace humanfit
