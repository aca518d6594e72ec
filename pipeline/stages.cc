// Stage keys and the skip-or-run mechanism (see stages.h).
#include "pipeline/stages.h"

#include "common/errors.h"
#include "common/files.h"
#include "common/version.h"
#include "dem/contact_laws.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <sstream>

namespace softcrystal
{
  std::string result_listing(const std::filesystem::path &folder)
  {
    namespace fs = std::filesystem;
    std::vector<std::string> lines;
    std::error_code          error;
    for (auto it = fs::recursive_directory_iterator(folder, error);
         !error && it != fs::recursive_directory_iterator(); it.increment(error))
      {
        const std::string name = fs::relative(it->path(), folder).generic_string();
        if (!it->is_regular_file() || name == "stage.key" || name == "stage.files")
          continue;
        lines.push_back(content_hash(read_file(it->path())) + ' ' + name + '\n');
      }
    std::sort(lines.begin(), lines.end(), [](const std::string &a, const std::string &b) {
      return a.substr(17) < b.substr(17);
    });
    std::string listing;
    for (const auto &line : lines)
      listing += line;
    return listing;
  }

  double timing_value(const std::filesystem::path &timing_file, const std::string &key)
  {
    if (!std::filesystem::exists(timing_file))
      return NAN;
    std::istringstream in(read_file(timing_file));
    std::string        line;
    while (std::getline(in, line))
      if (line.rfind(key + ":", 0) == 0)
        return std::stod(line.substr(key.size() + 1));
    return NAN;
  }

  std::string table_stage_inputs(const Scene &scene)
  {
    std::ostringstream out;
    const Crystal      crystal = build_crystal(scene.crystal);
    const ContactTable table   = scene.contact_table();
    const LawSet       laws    = scene.laws(table, crystal);
    for (std::size_t i = 0; i < laws.laws.size(); ++i)
      out << "law " << laws.labels[i] << ' ' << exact_string(laws.laws[i].k1()) << ' '
          << exact_string(laws.laws[i].k2()) << ' ' << exact_string(laws.laws[i].alpha()) << ' '
          << laws.sources[i] << '\n';
    // A calibrated coupling is part of the laws the DEM and the minimiser
    // use: a refit reruns them (the scene's entry still reads "fe").
    if (laws.multi_contact.enabled && scene.contact.coupling_saturation_from_fe)
      out << "coupling saturation " << exact_string(laws.multi_contact.saturation) << ' '
          << laws.multi_contact.saturation_source << '\n';
    return out.str();
  }

  namespace
  {
    /// Runs `work` where `mine` says, then agrees over `comm` on whether any
    /// rank failed: the failing rank rethrows its error, the others PeerFailure.
    void collectively(const MPI_Comm comm, const bool mine, const std::function<void()> &work)
    {
      std::exception_ptr error;
      if (mine)
        try
          {
            work();
          }
        catch (...)
          {
            error = std::current_exception();
          }
      int failed = error ? 1 : 0;
      MPI_Allreduce(MPI_IN_PLACE, &failed, 1, MPI_INT, MPI_MAX, comm);
      if (error)
        std::rethrow_exception(error);
      if (failed)
        throw PeerFailure();
    }

    bool is_root(const MPI_Comm comm)
    {
      int rank = 0;
      MPI_Comm_rank(comm, &rank);
      return rank == 0;
    }
  } // namespace

  void on_root(const MPI_Comm comm, const std::function<void()> &work)
  {
    collectively(comm, is_root(comm), work);
  }

  std::unique_ptr<OutputLock> lock_on_root(const MPI_Comm comm, const std::filesystem::path &folder)
  {
    std::unique_ptr<OutputLock> lock;
    on_root(comm, [&] { lock = std::make_unique<OutputLock>(folder); });
    return lock;
  }

  void on_every_rank(const MPI_Comm comm, const std::function<void()> &work)
  {
    collectively(comm, true, work);
  }

  StageReport run_stage(const std::string &name, const std::filesystem::path &out,
                        const std::string                                        &key,
                        const std::function<void(const std::filesystem::path &)> &work,
                        const MPI_Comm comm, const StageRanks ranks)
  {
    namespace fs = std::filesystem;
    StageReport report;
    report.name               = name;
    const fs::path done       = out / name;
    const fs::path partial    = out / (name + ".partial");
    const fs::path key_file   = done / "stage.key";
    const fs::path files_file = done / "stage.files";
    // Every rank decides from the same files before rank 0 touches them: the
    // key, and every result file as it was written (a truncated or deleted
    // result reruns the stage).
    const bool finished = fs::exists(key_file) && read_file(key_file) == key &&
                          fs::exists(files_file) && read_file(files_file) == result_listing(done);
    MPI_Barrier(comm);
    if (finished)
      {
        report.note = "skipped (inputs unchanged)";
        return report;
      }
    const auto start = std::chrono::steady_clock::now();
    on_root(comm, [&] {
      std::error_code error;
      fs::remove_all(partial, error);
      fs::create_directories(partial, error);
      if (error || !fs::is_directory(partial))
        throw InputError(partial.string(), "cannot create the stage folder: " + error.message(),
                         "a writable output folder");
    });
    collectively(comm, ranks == StageRanks::all || is_root(comm), [&] { work(partial); });
    on_root(comm, [&] {
      write_file_atomically(partial / "stage.files", result_listing(partial));
      write_file_atomically(partial / "stage.key", key);
      fs::remove_all(done);
      fs::rename(partial, done);
    });
    report.ran = true;
    report.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    report.note = "ran";
    return report;
  }
} // namespace softcrystal
