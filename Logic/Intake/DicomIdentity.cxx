#include "DicomIdentity.h"

#include "AnatomySeries.h"
#include "DicomStructure.h"
#include "DicomTags.h"
#include "DicomValues.h"
#include "InputError.h"

#include <gdcmDataSet.h>
#include <gdcmReader.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

namespace neuroglow
{
namespace
{
std::vector<std::string> SplitValues(const std::string& text)
{
  std::vector<std::string> values;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, '\\'))
  {
    values.push_back(TrimPadding(item));
  }
  return values;
}

// The file's bytes as GDCM's input stream, without copying them (a read costs a copy of the
// file otherwise: a third of the time for a 0.3 MB mosaic).
class BytesStream : public std::istream
{
public:
  explicit BytesStream(const std::vector<char>& bytes)
    : std::istream(&this->Buffer)
    , Buffer(bytes)
  {
  }

private:
  struct ViewBuffer : std::streambuf
  {
    explicit ViewBuffer(const std::vector<char>& bytes)
    {
      char* begin = const_cast<char*>(bytes.data()); // read only: the get area is never written
      this->setg(begin, begin, begin + bytes.size());
    }
    pos_type seekoff(off_type off, std::ios_base::seekdir dir, std::ios_base::openmode) override
    {
      char* target = (dir == std::ios_base::beg      ? this->eback()
                         : dir == std::ios_base::cur ? this->gptr()
                                                     : this->egptr()) +
        off;
      if (target < this->eback() || target > this->egptr())
      {
        return pos_type(off_type(-1));
      }
      this->setg(this->eback(), target, this->egptr());
      return pos_type(target - this->eback());
    }
    pos_type seekpos(pos_type pos, std::ios_base::openmode mode) override
    {
      return this->seekoff(off_type(pos), std::ios_base::beg, mode);
    }
  };
  ViewBuffer Buffer;
};

DicomIdentity IdentityOf(const gdcm::DataSet& ds)
{
  DicomIdentity id;
  id.patientName = TextValue(ds, Tags::PatientName);
  id.patientId = TextValue(ds, Tags::PatientID);
  id.patientBirthDate = TextValue(ds, Tags::PatientBirthDate);
  id.patientSex = TextValue(ds, Tags::PatientSex);
  id.studyInstanceUid = TextValue(ds, Tags::StudyInstanceUID);
  id.studyId = TextValue(ds, Tags::StudyID);
  id.studyDate = TextValue(ds, Tags::StudyDate);
  id.studyTime = TextValue(ds, Tags::StudyTime);
  id.studyDescription = TextValue(ds, Tags::StudyDescription);
  id.accessionNumber = TextValue(ds, Tags::AccessionNumber);
  id.referringPhysicianName = TextValue(ds, Tags::ReferringPhysicianName);
  id.seriesInstanceUid = TextValue(ds, Tags::SeriesInstanceUID);
  id.seriesDescription = TextValue(ds, Tags::SeriesDescription);
  id.modality = TextValue(ds, Tags::Modality);
  id.frameOfReferenceUid = TextValue(ds, Tags::FrameOfReferenceUID);
  id.manufacturer = TextValue(ds, Tags::Manufacturer);
  id.institutionName = TextValue(ds, Tags::InstitutionName);
  id.seriesNumber = IntegerValue(ds, Tags::SeriesNumber);
  const std::string imageType = TextValue(ds, Tags::ImageType);
  if (!imageType.empty())
  {
    id.imageType = SplitValues(imageType);
  }
  return id;
}
} // namespace

DicomIdentity ReadDicomIdentity(const std::string& file)
{
  std::ifstream in(file, std::ios::binary);
  if (!in)
  {
    throw InputError(file + ": no such file or not readable");
  }
  // One read: the structure walk and GDCM see the same bytes even if a writer is still at work.
  // In one block (istreambuf_iterator, char by char, took half a millisecond per mosaic).
  in.seekg(0, std::ios::end);
  std::vector<char> bytes(static_cast<std::size_t>(std::max<std::streamoff>(in.tellg(), 0)));
  in.seekg(0, std::ios::beg);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  bytes.resize(static_cast<std::size_t>(std::max<std::streamsize>(in.gcount(), 0)));
  CheckDicomStructure(bytes, file);
  BytesStream stream(bytes);
  gdcm::Reader reader;
  reader.SetStream(stream);
  const std::set<gdcm::Tag> skip;
  if (!reader.ReadUpToTag(gdcm::Tag(Tags::PixelData.group, Tags::PixelData.element), skip))
  {
    throw InputError(file + ": GDCM cannot read this DICOM file's header");
  }
  return IdentityOf(reader.GetFile().GetDataSet());
}

std::optional<DicomIdentity> AnatomyIdentity(const std::string& path)
{
  const AnatomySeries series = FindAnatomySeries(path);
  if (series.files.empty())
  {
    return std::nullopt; // NIfTI
  }
  return series.identity;
}

std::string SeriesName(const DicomIdentity& identity)
{
  std::string name = identity.seriesNumber >= 0 ? std::to_string(identity.seriesNumber) : std::string();
  if (!identity.seriesDescription.empty())
  {
    name += (name.empty() ? "\"" : " \"") + identity.seriesDescription + "\"";
  }
  if (name.empty())
  {
    name = identity.seriesInstanceUid.empty() ? std::string("(no UID)") : identity.seriesInstanceUid;
  }
  return name;
}

std::string PatientMismatch(const DicomIdentity& fmri, const DicomIdentity& t1)
{
  if (fmri.patientId.empty() || t1.patientId.empty() || fmri.patientId == t1.patientId)
  {
    return {};
  }
  return "patient ID of the fMRI (" + fmri.patientId + ") differs from the T1's (" + t1.patientId +
    "): check you have the right patient";
}

} // namespace neuroglow
